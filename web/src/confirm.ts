// The one confirmation dialog (#confirm-dialog) used before any command reaches a robot.
import { byId, setText } from './dom';

export interface ConfirmOptions {
  title: string;
  message: string;
  okLabel?: string;
  /** Red OK button for commands that stop robots. */
  danger?: boolean;
}

let pending: ((ok: boolean) => void) | null = null;

function dialog(): HTMLDialogElement {
  return byId<HTMLDialogElement>('confirm-dialog');
}

function settle(ok: boolean): void {
  const resolve = pending;
  pending = null;
  const d = dialog();
  if (d.open) d.close();
  resolve?.(ok);
}

/** Wires the dialog's buttons once at start-up. */
export function initConfirm(): void {
  const d = dialog();
  byId('confirm-ok').addEventListener('click', () => settle(true));
  byId('confirm-cancel').addEventListener('click', () => settle(false));
  // Escape closes a modal <dialog> with a 'cancel' event.
  d.addEventListener('cancel', (e) => {
    e.preventDefault();
    settle(false);
  });
}

/** Shows the dialog; resolves true on OK, false on Cancel/Escape (or when superseded). */
export function confirmAction(options: ConfirmOptions): Promise<boolean> {
  if (pending) settle(false);
  setText(byId('confirm-title'), options.title);
  setText(byId('confirm-message'), options.message);
  const ok = byId<HTMLButtonElement>('confirm-ok');
  setText(ok, options.okLabel ?? 'OK');
  ok.classList.toggle('danger', options.danger === true);
  ok.classList.toggle('primary', options.danger !== true);
  const d = dialog();
  return new Promise<boolean>((resolve) => {
    pending = resolve;
    d.showModal();
    byId<HTMLButtonElement>('confirm-cancel').focus();
  });
}
