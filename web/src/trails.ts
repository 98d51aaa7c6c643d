// Robot trails: accumulated from fleet frames, with gaps (page load, reconnects) filled
// from the mission's trajectories.json.
import type { RobotState, Trajectories } from './types';

/** Flat [t, x, y, t, x, y, …] per robot, sorted by t. */
export type Trail = number[];

const MIN_STEP_M = 0.05; // do not store jitter of a standing robot
const GAP_S = 1.5; // a trajectory sample fills a hole in the live trail wider than this

export class TrailStore {
  private readonly trails_ = new Map<number, Trail>();
  private revision_ = 0;

  get revision(): number {
    return this.revision_;
  }

  clear(): void {
    this.trails_.clear();
    ++this.revision_;
  }

  get(id: number): Trail | undefined {
    return this.trails_.get(id);
  }

  entries(): IterableIterator<[number, Trail]> {
    return this.trails_.entries();
  }

  /** Appends the robots' poses of one fleet frame at mission time t. */
  addFleet(t: number, robots: readonly RobotState[]): void {
    for (const r of robots) {
      let trail = this.trails_.get(r.id);
      if (!trail) this.trails_.set(r.id, (trail = []));
      const n = trail.length;
      if (n >= 3) {
        const lt = trail[n - 3]!;
        if (t < lt) continue; // late frame
        const dx = r.x - trail[n - 2]!;
        const dy = r.y - trail[n - 1]!;
        if (dx * dx + dy * dy < MIN_STEP_M * MIN_STEP_M) continue;
      }
      trail.push(t, r.x, r.y);
      ++this.revision_;
    }
  }

  /** Merges trajectory samples wherever the live trail has no point within GAP_S. */
  fill(traj: Trajectories): void {
    for (const [key, samples] of Object.entries(traj.robots)) {
      const id = Number(key);
      const live = this.trails_.get(id) ?? [];
      const merged: number[] = [];
      let li = 0;
      for (const s of samples) {
        const [t, x, y] = s;
        while (li < live.length && live[li]! <= t) {
          merged.push(live[li]!, live[li + 1]!, live[li + 2]!);
          li += 3;
        }
        const prevT = merged.length >= 3 ? merged[merged.length - 3]! : -Infinity;
        const nextT = li < live.length ? live[li]! : Infinity;
        if (t - prevT > GAP_S && nextT - t > GAP_S) merged.push(t, x, y);
      }
      while (li < live.length) {
        merged.push(live[li]!, live[li + 1]!, live[li + 2]!);
        li += 3;
      }
      this.trails_.set(id, merged);
    }
    ++this.revision_;
  }
}

/** Pose of a robot at time t from its 1 Hz samples, interpolated; null outside them. */
export function poseAt(
  samples: readonly [number, number, number, number][],
  t: number,
): { x: number; y: number; theta: number } | null {
  const n = samples.length;
  if (n === 0 || t < samples[0]![0]) return null;
  if (t >= samples[n - 1]![0]) {
    const s = samples[n - 1]!;
    return { x: s[1], y: s[2], theta: s[3] };
  }
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (samples[mid]![0] <= t) lo = mid;
    else hi = mid;
  }
  const a = samples[lo]!;
  const b = samples[hi]!;
  const u = b[0] > a[0] ? (t - a[0]) / (b[0] - a[0]) : 0;
  let dth = b[3] - a[3];
  while (dth > Math.PI) dth -= 2 * Math.PI;
  while (dth < -Math.PI) dth += 2 * Math.PI;
  return { x: a[1] + u * (b[1] - a[1]), y: a[2] + u * (b[2] - a[2]), theta: a[3] + u * dth };
}
