// Colours that carry meaning: one per robot id, one per mode and severity.
import type { MissionState, RobotMode, Severity } from './types';

// 16 well-separated hues that read on both the dark UI and the light (free) map cells.
const ROBOT_PALETTE = [
  '#3b9cff', '#ff8a1f', '#2fc46b', '#ef4f6a', '#a77bff', '#e0c020', '#1fc8d4', '#ff6fd0',
  '#8fd14f', '#ff5a36', '#6c8cff', '#d9a06b', '#00b39b', '#c45cf0', '#f2f26b', '#9aa4b2',
];

export function robotColor(id: number): string {
  return ROBOT_PALETTE[((id % ROBOT_PALETTE.length) + ROBOT_PALETTE.length) % ROBOT_PALETTE.length]!;
}

export const MODE_CLASS: Record<RobotMode, string> = {
  idle: 'mode-idle',
  exploring: 'mode-exploring',
  returning: 'mode-returning',
  done: 'mode-done',
  aborted: 'mode-aborted',
  stuck: 'mode-stuck',
  failed: 'mode-failed',
};

export function modeClass(mode: string): string {
  return (MODE_CLASS as Record<string, string>)[mode] ?? 'mode-unknown';
}

export function severityClass(s: Severity | string): string {
  return s === 'error' ? 'sev-error' : s === 'warning' ? 'sev-warning' : 'sev-info';
}

export function missionStateClass(s: MissionState | 'none'): string {
  return `mstate-${s}`;
}
