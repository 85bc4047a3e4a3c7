// The binary frame of /api/runs/ID/stream?encoding=f32|f64&fields=… (README "Binary frame
// stream"), decoded into the shape of a JSON `frame` message, so the page draws either alike.
// Little-endian; a 40-byte header, one column of n values per field in the mask, then a 16-byte
// trailer with the frame's closest pair (f64 distance, i32 and i32 robots; ∞ and −1 for none).

// The server's frame field table (engine/frame_fields.h), in its order: bit k of the mask.
export const FRAME_FIELDS = ['x', 'y', 'theta', 'vx', 'vy', 'omega', 'ex', 'ey', 'etheta',
  'e_norm', 'uce_r', 'uce_l', 'uci_r', 'uci_l'];

// What the dashboard draws: poses and ‖eᵢ‖ for the scene and error plots, the wheel torques for
// the Uᶜᵉ / Uᶜⁱ plots.
export const PAGE_FIELDS = ['x', 'y', 'theta', 'e_norm', 'uce_r', 'uce_l', 'uci_r', 'uci_l'];

export function streamQuery(fields = PAGE_FIELDS, encoding = 'f32') {
  return `encoding=${encoding}&fields=${fields.join(',')}`;
}

const HEADER = 40;
const TRAILER = 16;

export function decodeFrame(buffer) {
  const view = new DataView(buffer);
  if (buffer.byteLength < HEADER || view.getUint8(0) !== 1) {
    throw new Error(`not a binary frame (${buffer.byteLength} bytes, type ${buffer.byteLength ? view.getUint8(0) : '-'})`);
  }
  const width = view.getUint8(1);
  const n = view.getUint32(4, true);
  const mask = view.getUint32(32, true);
  const frame = {
    type: 'frame',
    run: Number(view.getBigInt64(8, true)),
    index: Number(view.getBigInt64(16, true)),
    t: view.getFloat64(24, true),
    region_active: view.getUint8(2) === 1,
    robots: Array.from({ length: n }, () => ({ uce: [null, null], uci: [null, null] })),
  };
  let offset = HEADER;
  for (let k = 0; k < FRAME_FIELDS.length; k++) {
    if (!(mask & (1 << k))) continue;
    if (offset + n * width > buffer.byteLength) throw new Error(`binary frame cut short at field ${FRAME_FIELDS[k]}`);
    const column = width === 4
      ? new Float32Array(buffer.slice(offset, offset + 4 * n))
      : new Float64Array(buffer.slice(offset, offset + 8 * n));
    offset += n * width;
    const name = FRAME_FIELDS[k];
    const pair = name.startsWith('uce_') ? 'uce' : name.startsWith('uci_') ? 'uci' : null;
    const slot = name.endsWith('_r') ? 0 : 1;
    for (let i = 0; i < n; i++) {
      if (pair) frame.robots[i][pair][slot] = column[i];
      else frame.robots[i][name] = column[i];
    }
  }
  if (offset + TRAILER <= buffer.byteLength) {
    const distance = view.getFloat64(offset, true);
    const first = view.getInt32(offset + 8, true);
    frame.min_robot_distance = Number.isFinite(distance) ? distance : null;
    frame.closest_robots = first >= 0 ? [first, view.getInt32(offset + 12, true)] : null;
  }
  return frame;
}
