// The live WebSocket (/api/v1/live on the page's own origin): subscribes, resumes after a
// drop with the highest tile version held, reconnects with backoff, and reports its state.
import { api } from './api';
import { setText } from './dom';
import { decodeTileFrame } from './tiles';
import type { ClientMessage, ServerMessage, SubscribeMsg, TileFrame } from './types';

export type ConnectionState =
  | 'connecting'
  | 'connected'
  | 'reconnecting'
  | 'unauthenticated'
  | 'stopped';

export interface Subscription {
  /** Omitted: the server's live or last mission. */
  mission?: number;
  /** Highest tile version already held for that mission (0 = everything). */
  tilesSince: number;
}

export interface LiveHandlers {
  message(msg: ServerMessage): void;
  tiles(frame: TileFrame): void;
  state(state: ConnectionState, detail: string): void;
}

export interface LiveOptions {
  /** What to subscribe to, asked again on every (re)connect. */
  subscription(): Subscription;
  /** ws(s)://host/api/v1/live of the page's origin by default. */
  url?: string;
  /** Application-level ping period; the server drops a client silent for 15 s. */
  pingIntervalMs?: number;
  /** A socket with no inbound message for this long is considered dead. */
  idleTimeoutMs?: number;
}

export function liveUrl(loc: Location = window.location): string {
  const scheme = loc.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${scheme}//${loc.host}/api/v1/live`;
}

const BACKOFF_MS = [500, 1000, 2000, 4000, 8000];

/** Owned by the page's event loop; not re-entrant. */
export class LiveConnection {
  private ws_: WebSocket | null = null;
  private state_: ConnectionState = 'stopped';
  private attempt_ = 0;
  private retryTimer_: number | undefined;
  private pingTimer_: number | undefined;
  private lastInboundMs_ = 0;
  private running_ = false;
  private readonly url_: string;
  private readonly pingMs_: number;
  private readonly idleMs_: number;

  constructor(
    private readonly handlers: LiveHandlers,
    private readonly options: LiveOptions,
  ) {
    this.url_ = options.url ?? liveUrl();
    this.pingMs_ = options.pingIntervalMs ?? 5000;
    this.idleMs_ = options.idleTimeoutMs ?? 15000;
  }

  get state(): ConnectionState {
    return this.state_;
  }

  start(): void {
    if (this.running_) return;
    this.running_ = true;
    this.attempt_ = 0;
    this.open_('connecting');
  }

  stop(): void {
    this.running_ = false;
    window.clearTimeout(this.retryTimer_);
    this.closeSocket_();
    this.setState_('stopped', '');
  }

  /** Drops the socket and subscribes afresh at once (e.g. a new mission started). */
  resubscribe(): void {
    if (!this.running_) return;
    window.clearTimeout(this.retryTimer_);
    this.closeSocket_();
    this.open_('connecting');
  }

  send(msg: ClientMessage): boolean {
    if (!this.ws_ || this.ws_.readyState !== WebSocket.OPEN) return false;
    this.ws_.send(JSON.stringify(msg));
    return true;
  }

  private setState_(state: ConnectionState, detail: string): void {
    this.state_ = state;
    this.handlers.state(state, detail);
  }

  private open_(state: ConnectionState): void {
    this.setState_(state, this.attempt_ > 0 ? `attempt ${this.attempt_ + 1}` : '');
    let ws: WebSocket;
    try {
      ws = new WebSocket(this.url_);
    } catch (e) {
      this.scheduleRetry_(String(e));
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws_ = ws;
    let opened = false;

    ws.onopen = () => {
      opened = true;
      this.lastInboundMs_ = performance.now();
      const sub = this.options.subscription();
      const msg: SubscribeMsg = { type: 'subscribe', tiles_since: sub.tilesSince };
      if (sub.mission !== undefined) msg.mission = sub.mission;
      ws.send(JSON.stringify(msg));
      this.startHeartbeat_();
    };

    ws.onmessage = (ev: MessageEvent) => {
      this.lastInboundMs_ = performance.now();
      if (typeof ev.data === 'string') {
        let msg: ServerMessage;
        try {
          msg = JSON.parse(ev.data) as ServerMessage;
        } catch {
          console.warn('live: malformed JSON from server', ev.data);
          return;
        }
        if (msg.type === 'hello') {
          this.attempt_ = 0;
          this.setState_('connected', '');
        }
        this.handlers.message(msg);
      } else if (ev.data instanceof ArrayBuffer) {
        try {
          this.handlers.tiles(decodeTileFrame(ev.data));
        } catch (e) {
          console.warn('live: bad tile frame', e);
        }
      }
    };

    ws.onclose = (ev: CloseEvent) => {
      if (this.ws_ !== ws) return; // superseded by resubscribe()
      this.ws_ = null;
      this.stopHeartbeat_();
      if (!this.running_) return;
      if (!opened) {
        // The upgrade was refused or the server is down: tell a lost session apart.
        void this.checkSessionThenRetry_(`no connection (${ev.code})`);
      } else {
        this.scheduleRetry_(`closed (${ev.code}${ev.reason ? ` ${ev.reason}` : ''})`);
      }
    };
    ws.onerror = () => {
      // onclose follows and decides.
    };
  }

  private async checkSessionThenRetry_(detail: string): Promise<void> {
    try {
      const s = await api.session();
      if (!s.authenticated) {
        this.running_ = false;
        this.setState_('unauthenticated', 'log in again');
        return;
      }
    } catch {
      // Server unreachable: keep retrying.
    }
    if (this.running_) this.scheduleRetry_(detail);
  }

  private scheduleRetry_(detail: string): void {
    const base = BACKOFF_MS[Math.min(this.attempt_, BACKOFF_MS.length - 1)]!;
    const delay = base * (0.8 + 0.4 * Math.random());
    ++this.attempt_;
    this.setState_('reconnecting', `${detail}; retry in ${(delay / 1000).toFixed(1)} s`);
    window.clearTimeout(this.retryTimer_);
    this.retryTimer_ = window.setTimeout(() => {
      if (this.running_) this.open_('reconnecting');
    }, delay);
  }

  private startHeartbeat_(): void {
    this.stopHeartbeat_();
    this.pingTimer_ = window.setInterval(() => {
      if (performance.now() - this.lastInboundMs_ > this.idleMs_) {
        // Silent server: force a reconnect rather than wait for TCP to notice.
        this.ws_?.close(4000, 'idle');
        return;
      }
      this.send({ type: 'ping' });
    }, this.pingMs_);
  }

  private stopHeartbeat_(): void {
    window.clearInterval(this.pingTimer_);
    this.pingTimer_ = undefined;
  }

  private closeSocket_(): void {
    const ws = this.ws_;
    this.ws_ = null;
    this.stopHeartbeat_();
    if (ws) {
      ws.onopen = ws.onmessage = ws.onclose = ws.onerror = null;
      ws.close(1000);
    }
  }
}

/** The status-bar indicator (#connection-state): text is the bare state name. */
export class ConnectionIndicator {
  constructor(private readonly root: HTMLElement) {}

  show(state: ConnectionState, detail: string): void {
    this.root.dataset['state'] = state;
    setText(this.root, state);
    this.root.title = detail ? `${state}: ${detail}` : state;
  }
}
