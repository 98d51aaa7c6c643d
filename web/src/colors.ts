// Colours that carry meaning: one per robot id, one per mode and severity.
import type { MissionState, RobotMode, Severity } from './types';

// 24 well-separated hues that read on both the dark UI and the light (free) map cells:
// a 20-robot fleet (issue 17 §4) gets a colour of its own for every robot.
const ROBOT_PALETTE = [
  '#3b9cff', '#ff8a1f', '#2fc46b', '#ef4f6a', '#a77bff', '#e0c020', '#1fc8d4', '#ff6fd0',
  '#8fd14f', '#ff5a36', '#6c8cff', '#d9a06b', '#00b39b', '#c45cf0', '#f2f26b', '#9aa4b2',
  '#7ee0ff', '#ffb3c7', '#b4e34a', '#c98a3a', '#5f7fd6', '#ff9e6e', '#3ad6a0', '#e6a3ff',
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
