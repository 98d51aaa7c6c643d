// Typed client of the REST API (docs/api.md, "REST"). Every failure becomes an ApiError
// carrying the server's {"error": {"code", "message"}} so panels can show it verbatim.
import type {
  CoverageFile,
  EventsFile,
  Fleet,
  Mission,
  MissionList,
  Placement,
  PlaceRequest,
  PlacementStatus,
  StartMissionRequest,
  Trajectories,
} from './types';

const BASE = '/api/v1';

export class ApiError extends Error {
  constructor(
    /** HTTP status; 0 when the request never got an answer. */
    readonly status: number,
    /** The API's error code (e.g. FAILED_PRECONDITION), or NETWORK / HTTP_<status>. */
    readonly code: string,
    message: string,
  ) {
    super(message);
    this.name = 'ApiError';
  }
}

async function errorFrom(response: Response): Promise<ApiError> {
  let code = `HTTP_${response.status}`;
  let message = `${response.status} ${response.statusText}`.trim();
  try {
    const body: unknown = await response.json();
    const err = (body as { error?: { code?: unknown; message?: unknown } } | null)?.error;
    if (err && typeof err.message === 'string') message = err.message;
    if (err && typeof err.code === 'string') code = err.code;
  } catch {
    // Not JSON (e.g. 431 from the parser): keep the status line.
  }
  return new ApiError(response.status, code, message);
}

async function request(
  method: string,
  path: string,
  body?: unknown,
  headers: Record<string, string> = {},
): Promise<Response> {
  const init: RequestInit = { method, credentials: 'same-origin', headers: { ...headers } };
  if (body !== undefined) {
    init.body = JSON.stringify(body);
    (init.headers as Record<string, string>)['Content-Type'] = 'application/json';
  }
  let response: Response;
  try {
    response = await fetch(BASE + path, init);
  } catch (e) {
    throw new ApiError(0, 'NETWORK', `cannot reach the ground station (${String(e)})`);
  }
  if (!response.ok && response.status !== 304) throw await errorFrom(response);
  return response;
}

async function json<T>(method: string, path: string, body?: unknown): Promise<T> {
  const response = await request(method, path, body);
  return (await response.json()) as T;
}

export const api = {
  health: () => json<{ ok: boolean; version: string }>('GET', '/health'),
  session: () => json<{ authenticated: boolean }>('GET', '/session'),
  login: (token: string) => json<{ ok: boolean }>('POST', '/login', { token }),
  logout: () => json<{ ok: boolean }>('POST', '/logout', {}),

  fleet: () => json<Fleet>('GET', '/fleet'),
  missions: () => json<MissionList>('GET', '/missions'),
  mission: (id: number) => json<Mission>('GET', `/missions/${id}`),
  startMission: (req: StartMissionRequest) => json<Mission>('POST', '/missions', req),
  abortMission: (id: number) => json<Mission>('POST', `/missions/${id}/abort`, {}),
  stopRobot: (id: number) => json<{ ok: boolean }>('POST', `/robots/${id}/stop`, {}),
  // Issue 17 §6: the start dialog.
  placement: () => json<PlacementStatus>('GET', '/placement'),
  place: (req: PlaceRequest) => json<Placement>('POST', '/placement', req),
  /** The floor plan's PNG (row 0 = the plan's top). */
  async floorPlan(): Promise<Blob> {
    const response = await request('GET', '/floor_plan.png');
    return response.blob();
  },

  trajectories: (id: number) => json<Trajectories>('GET', `/missions/${id}/trajectories.json`),
  coverage: (id: number) => json<CoverageFile>('GET', `/missions/${id}/coverage.json`),
  events: (id: number) => json<EventsFile>('GET', `/missions/${id}/events.json`),

  /** The binary tile frame of the map at mission time `until` (all tiles without it). */
  async tiles(id: number, until?: number): Promise<ArrayBuffer> {
    const q = until === undefined ? '' : `?until=${encodeURIComponent(until.toFixed(3))}`;
    const response = await request('GET', `/missions/${id}/tiles${q}`);
    return response.arrayBuffer();
  },

  /**
   * The mission's coloured 3D map (binary PLY, docs/api.md): `ply` null when it has none yet
   * (404); `unchanged` when the server answers 304 to the ETag of the last answer.
   */
  async map3dPly(id: number, etag: string | null): Promise<Map3dAnswer> {
    try {
      const headers: Record<string, string> = etag ? { 'If-None-Match': etag } : {};
      const response = await request('GET', `/missions/${id}/map3d.ply`, undefined, headers);
      if (response.status === 304) return { ply: null, etag, unchanged: true };
      const buffer = await response.arrayBuffer();
      return { ply: buffer, etag: response.headers.get('ETag'), unchanged: false };
    } catch (e) {
      if (e instanceof ApiError && e.status === 404) return { ply: null, etag: null, unchanged: false };
      throw e;
    }
  },
};

export interface Map3dAnswer {
  ply: ArrayBuffer | null;
  etag: string | null;
  unchanged: boolean;
}

export type DownloadName =
  | 'map.pgm'
  | 'map.yaml'
  | 'map.png'
  | 'map3d.ply'
  | 'topology.json' // Issue 15 §3–4.
  | 'walls.geojson' // Issue 15 §2 (walls5).
  | 'bundle.zip';
export const DOWNLOADS: readonly DownloadName[] = [
  'map.pgm',
  'map.yaml',
  'map.png',
  'map3d.ply',
  'topology.json', // Issue 15 §3–4.
  'walls.geojson', // Issue 15 §2 (walls5).
  'bundle.zip',
];

export function downloadUrl(mission: number, name: DownloadName): string {
  return `${BASE}/missions/${mission}/${name}`;
}

/** A one-line description of any error for toasts and form messages. */
export function describeError(e: unknown): string {
  if (e instanceof ApiError) return e.status ? `${e.message} (${e.code})` : e.message;
  if (e instanceof Error) return e.message;
  return String(e);
}
