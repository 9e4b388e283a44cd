// Tolerant readers for what the planning stages put into report.json and the folder's JSON
// files. Field names that are not part of the fixed contract are found by shape, not by name:
// a per-face array has one entry per workpiece triangle; a path is a list of segments with
// points. Anything that does not fit is ignored (the layer then says "not in this folder").

/** A per-face number array (length = triangles) under a key matching `key`, searched to depth 4. */
export function extractFaceValues(doc: unknown, triangles: number, key: RegExp, ints: boolean): Int32Array | Float32Array | null {
  if (triangles <= 0) return null;
  let found: number[] | null = null;
  const walk = (v: unknown, depth: number, name: string) => {
    if (found || depth > 4 || v === null || typeof v !== 'object') return;
    if (Array.isArray(v)) {
      if (key.test(name) && v.length === triangles && v.every((x) => x === null || typeof x === 'number')) {
        // null: no value there (-1 for ids, NaN for measurements).
        if (!ints || v.every((x) => x === null || Number.isInteger(x))) found = v.map((x) => (x === null ? (ints ? -1 : NaN) : x));
      }
      return;
    }
    for (const [k, x] of Object.entries(v as Record<string, unknown>)) walk(x, depth + 1, k);
  };
  walk(doc, 0, '');
  if (!found) return null;
  return ints ? Int32Array.from(found) : Float32Array.from(found);
}

export interface PathLine { task: string; toolOn: boolean; points: number[] }

function point(p: unknown): [number, number, number] | null {
  if (Array.isArray(p) && p.length >= 3 && p.slice(0, 3).every((x) => typeof x === 'number')) return [p[0], p[1], p[2]];
  if (p && typeof p === 'object') {
    const o = p as Record<string, unknown>;
    const mm = o.pos_mm ?? o.tcp_mm ?? o.surface_mm;
    if (mm) return point(mm);
    const m = o.tcp ?? o.pos ?? o.surface; // metres (rosi_core::path::PathPoint)
    const q = point(m);
    if (q) return [q[0] * 1e3, q[1] * 1e3, q[2] * 1e3];
  }
  return null;
}

/** Polylines from objects holding `segments: [{tool_on, points: [...]}]` (world frame). */
export function extractPaths(doc: unknown, source: string): PathLine[] {
  const out: PathLine[] = [];
  const walk = (v: unknown, depth: number, task: string) => {
    if (depth > 5 || v === null || typeof v !== 'object') return;
    if (Array.isArray(v)) {
      for (const x of v) walk(x, depth + 1, task);
      return;
    }
    const o = v as Record<string, unknown>;
    const t = typeof o.task === 'string' ? o.task : task;
    if (Array.isArray(o.segments)) {
      for (const s of o.segments as Record<string, unknown>[]) {
        if (!s || !Array.isArray(s.points)) continue;
        const pts: number[] = [];
        for (const p of s.points) {
          const q = point(p);
          if (q) pts.push(...q);
        }
        const on = typeof s.tool_on === 'boolean' ? s.tool_on : s.kind !== 'transition';
        if (pts.length >= 6) out.push({ task: t, toolOn: on, points: pts });
      }
      return;
    }
    for (const x of Object.values(o)) walk(x, depth + 1, t);
  };
  const m = /T_ROB\d+/.exec(source);
  walk(doc, 0, m ? m[0] : '');
  return out;
}
