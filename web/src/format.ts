// Number and time formatting shared by the panels.

/** Seconds → "mm:ss" (or "h:mm:ss" past an hour); negative or NaN → "--:--". */
export function formatClock(seconds: number | null | undefined): string {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds) || seconds < 0) {
    return '--:--';
  }
  const s = Math.floor(seconds);
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  const ss = String(s % 60).padStart(2, '0');
  return h > 0 ? `${h}:${String(m).padStart(2, '0')}:${ss}` : `${String(m).padStart(2, '0')}:${ss}`;
}

export function formatArea(m2: number | null | undefined): string {
  if (m2 === null || m2 === undefined || !Number.isFinite(m2)) return '—';
  return m2 >= 1000 ? `${(m2 / 1000).toFixed(2)}k m²` : `${m2.toFixed(1)} m²`;
}

export function formatPercent(fraction: number | null | undefined, digits = 0): string {
  if (fraction === null || fraction === undefined || !Number.isFinite(fraction)) return '—';
  return `${(fraction * 100).toFixed(digits)} %`;
}

export function formatWallTime(wallMs: number): string {
  const d = new Date(wallMs);
  return d.toLocaleTimeString(undefined, { hour12: false });
}

export function formatWallDate(wallMs: number): string {
  const d = new Date(wallMs);
  const date = d.toLocaleDateString(undefined, { year: 'numeric', month: 'short', day: '2-digit' });
  return `${date} ${d.toLocaleTimeString(undefined, { hour12: false, hour: '2-digit', minute: '2-digit' })}`;
}
