// Message and resource types of the ground-station API (docs/api.md is the contract).
// Distances in metres, angles in radians (CCW, mission frame), `t` in mission seconds,
// `wall_ms` in milliseconds since the Unix epoch.

export type MissionState = 'running' | 'finished' | 'aborted';
export type EndReason = 'all_finished' | 'time_limit' | 'aborted' | 'server_restart';
export type Strategy = 'minpos' | 'nearest' | 'greedy';

export interface Mission {
  id: number;
  state: MissionState;
  robots: number[];
  time_limit_s: number;
  strategy: string;
  created_wall_ms: number;
  started_t: number | null;
  ended_t: number | null;
  elapsed_s: number;
  end_reason: EndReason | null;
  explored_m2: number;
  /** Explored fraction of the reference floor plan; null without a reference map. */
  coverage: number | null;
  /** Keyframes recorded by each robot vs stored by the station; null when unknown (docs/api.md). */
  keyframes?: MissionKeyframes | null;
  /** The station's pose graph of the mission; null when the station does not hold it. */
  map_optimization?: MapOptimization | null;
  /** Mission time at which a station that started late adopted it; null if a station started it. */
  adopted_t?: number | null;
  /** RGB-D keyframes in the mission's 3D map: 0 = no RGB-D (no map3d.ply); null = not known (issue 14 §4). */
  rgbd_keyframes?: number | null;
}

export interface MissionKeyframes {
  robots: { robot: number; recorded: number; stored: number; missing: number }[];
  complete: boolean;
  in_map: number;
}

/** The station's joint pose graph over every robot's keyframes (docs/api.md). */
export interface MapOptimization {
  keyframes: number;
  closures: number;
  inter_robot_closures: number;
  optimizations: number;
  /** Mission time of the newest keyframe in the last optimisation. */
  last_t: number | null;
  last_wall_ms: number | null;
  last_solve_ms: number;
  max_solve_ms: number;
  last_rebuild_ms: number;
  /** Keyframes waiting for the graph at the last optimisation (0: it keeps pace). */
  queued: number;
  /** The final optimisation (after the mission's end) is applied. */
  final: boolean;
}

export type RobotMode = 'idle' | 'exploring' | 'returning' | 'done' | 'aborted' | 'stuck' | 'failed';

export type Point = [number, number];

export interface RobotState {
  id: number;
  x: number;
  y: number;
  theta: number;
  v: number;
  w: number;
  /** 0..1 */
  battery: number;
  mode: RobotMode;
  alive: boolean;
  last_seen_s: number;
  target: Point | null;
  path: Point[];
  distance: number;
  frontiers: number;
  /** How well the robot knows where it is (docs/api.md); absent from older stations. */
  localisation?: LocalisationState;
  /** 0..1 */
  localisation_quality?: number;
  /** The Kinect's calibration against the LIDAR (docs/api.md); absent from older stations. */
  calibration?: CalibrationState;
  /** Metres RMS of the calibration's wall offsets; 0 unless "ok". */
  calibration_residual?: number;
  detail: string;
}

export type CalibrationState = 'none' | 'running' | 'ok' | 'refused';

export type LocalisationState = 'ok' | 'degraded' | 'lost';

/** `GET /api/v1/fleet` and the `fleet` message without `type`. */
export interface Fleet {
  t: number;
  wall_ms: number;
  mission: Mission | null;
  robots: RobotState[];
  store?: StoreHealth; // Issue 18 §7.
  placement?: Placement | null; // Issue 17 §6.
}

/** Issue 17 §6: a start-area placement and what became of it (docs/api.md "Placement"). */
export type PlacementState = 'placing' | 'placed' | 'refused';
export interface Placement {
  id: number;
  state: PlacementState;
  x: number;
  y: number;
  theta: number | null;
  message: string;
  /** One [x, y, theta] per robot once placed. */
  starts: [number, number, number][];
  requested_wall_ms: number;
  answered_wall_ms: number | null;
}

/** GET /api/v1/placement: the last placement and the floor plan it is checked on. */
export interface PlacementStatus {
  placement: Placement | null;
  floor_plan: {
    resolution: number;
    origin: [number, number];
    width: number;
    height: number;
    image: string;
  } | null;
}

export interface PlaceRequest {
  x: number;
  y: number;
  theta: number | null;
}

/** Issue 18 §7: whether the station's mission database can be written (docs/api.md "fleet"). */
export interface StoreHealth {
  writable: boolean;
  reason: string;
  waiting_rows: number;
  failed_rows: number;
  blocked_since_ms: number | null;
}

export type EventKind = 'command' | 'mission' | 'robot' | 'alert';
export type Severity = 'info' | 'warning' | 'error';

export interface MissionEvent {
  id: number;
  wall_ms: number;
  t: number;
  kind: EventKind;
  severity: Severity;
  robot: number | null;
  who: string;
  message: string;
}

export interface StartMissionRequest {
  robots?: number;
  time_limit_s?: number;
  strategy?: Strategy;
}

/** `trajectories.json`: robot id → [[t, x, y, theta], …] at 1 Hz. */
export interface Trajectories {
  robots: Record<string, [number, number, number, number][]>;
}

/** `coverage.json`: [[t, explored_m2, fraction_or_null], …]. */
export interface CoverageFile {
  samples: [number, number, number | null][];
}

export interface EventsFile {
  events: MissionEvent[];
}

export interface MissionList {
  missions: Mission[];
}

// ---- WebSocket, server → client (text) ----

export interface HelloMsg {
  type: 'hello';
  mission: Mission | null;
  server_wall_ms: number;
}

export interface FleetMsg extends Fleet {
  type: 'fleet';
}

export interface FrontiersMsg {
  type: 'frontiers';
  t: number;
  points: Point[];
}

export interface CoverageMsg {
  type: 'coverage';
  t: number;
  elapsed_s: number;
  explored_m2: number;
  fraction: number | null;
}

export interface EventMsg {
  type: 'event';
  event: MissionEvent;
}

export interface MissionMsg {
  type: 'mission';
  mission: Mission;
}

export interface PongMsg {
  type: 'pong';
}

export interface ErrorMsg {
  type: 'error';
  message: string;
}

export type ServerMessage =
  | HelloMsg
  | FleetMsg
  | FrontiersMsg
  | CoverageMsg
  | EventMsg
  | MissionMsg
  | PongMsg
  | ErrorMsg;

// ---- WebSocket, client → server ----

export interface SubscribeMsg {
  type: 'subscribe';
  mission?: number;
  tiles_since: number;
}

export interface PingMsg {
  type: 'ping';
}

export type ClientMessage = SubscribeMsg | PingMsg;

// ---- Binary tile frames ----

export const TILE_SIZE = 64;
export const TILE_CELLS = TILE_SIZE * TILE_SIZE;
export const UNKNOWN_CELL = 255;

export interface Tile {
  tx: number;
  ty: number;
  version: number;
  /** metres per cell */
  resolution: number;
  /** mission seconds of this version */
  t: number;
  /** 64×64, row-major, row 0 at the lowest y; 0..100 occupancy %, 255 unknown. */
  cells: Uint8Array;
}

export interface TileFrame {
  mission: number;
  tiles: Tile[];
}
