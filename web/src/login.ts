// Login: when GET /api/v1/session says unauthenticated, a token form posts to
// /api/v1/login (which sets the session cookie) before the dashboard starts.
import { api, describeError } from './api';
import { byId, setText } from './dom';

/** Resolves once the browser holds a valid session (at once if it already does). */
export async function ensureSession(): Promise<void> {
  const view = byId('login-view');
  for (;;) {
    try {
      const s = await api.session();
      if (s.authenticated) {
        view.hidden = true;
        return;
      }
      break;
    } catch (e) {
      // Server not reachable yet: show it and retry.
      showLogin(view);
      setText(byId('login-message'), `Ground station unreachable: ${describeError(e)}. Retrying…`);
      await new Promise((r) => setTimeout(r, 2000));
    }
  }
  showLogin(view);
  setText(byId('login-message'), '');
  return new Promise<void>((resolve) => {
    const form = byId<HTMLFormElement>('login-form');
    const input = byId<HTMLInputElement>('login-token');
    const submit = byId<HTMLButtonElement>('login-submit');
    input.focus();
    const onSubmit = async (e: Event) => {
      e.preventDefault();
      const token = input.value.trim();
      if (!token) {
        setText(byId('login-message'), 'Enter the operator token.');
        return;
      }
      submit.disabled = true;
      setText(byId('login-message'), 'Checking…');
      try {
        await api.login(token);
        input.value = '';
        setText(byId('login-message'), '');
        view.hidden = true;
        form.removeEventListener('submit', onSubmit);
        resolve();
      } catch (err) {
        setText(byId('login-message'), describeError(err));
        input.select();
      } finally {
        submit.disabled = false;
      }
    };
    form.addEventListener('submit', onSubmit);
  });
}

function showLogin(view: HTMLElement): void {
  view.hidden = false;
}

export async function logout(): Promise<void> {
  try {
    await api.logout();
  } finally {
    window.location.reload();
  }
}
