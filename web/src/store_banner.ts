// Issue 18 §7: the top bar's badge when the station's mission database cannot
// be written (a full disk). The station keeps the rows in memory and retries;
// the badge says so and goes away when it writes again (docs/operations.md
// "A full disk").
import type { StoreHealth } from './types';

export class StoreBanner {
  constructor(private readonly el: HTMLElement) {}

  update(store: StoreHealth | undefined): void {
    const blocked = store !== undefined && !store.writable;
    this.el.hidden = !blocked;
    this.el.dataset.state = blocked ? 'blocked' : 'ok';
    if (!blocked) return;
    const since =
      store.blocked_since_ms !== null
        ? `, since ${new Date(store.blocked_since_ms).toLocaleTimeString()}`
        : '';
    this.el.textContent = `Storage: ${store.reason || 'cannot write'}`;
    this.el.title =
      `The mission database cannot be written (${store.reason})${since}: ` +
      `${store.waiting_rows} row(s) kept in memory and retried, ${store.failed_rows} not stored. ` +
      'Nothing committed is lost; free space under the data folder.';
  }
}
