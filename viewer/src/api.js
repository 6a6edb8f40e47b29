// The server's API (python/ressort/viewer/server.py) and the frame packet (python/ressort/viewer/frames.py):
//   GET api/manifest, api/report, api/topology/<i>/<triangles|springs>, api/fields, api/frame/<k>.

/** An API request that failed: `status` is the HTTP status (0 when the server could not be reached). */
export class ApiError extends Error {
  constructor(message, status = 0) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
  }
}

const MAGIC = 0x31465352; // "RSF1" read as a little-endian uint32

async function request(path) {
  let response;
  try {
    response = await fetch(path, { cache: 'no-cache' });
  } catch (error) {
    throw new ApiError(`the viewer's server cannot be reached (${error.message}); is \`ressort view\` still running?`);
  }
  if (!response.ok) {
    // The server answers errors as {"error": message}.
    let message = `${path}: HTTP ${response.status}`;
    try {
      const body = await response.json();
      if (body && body.error) message = body.error;
    } catch {
      // not JSON: keep the status line
    }
    throw new ApiError(message, response.status);
  }
  return response;
}

export async function fetchManifest() {
  return (await request('api/manifest')).json();
}

/** The soft bodies' fields: label, unit and range over the whole bake of each, and the soft bodies. */
export async function fetchFields() {
  return (await request('api/fields')).json();
}

/** Object `index`'s triangles or springs as a Uint32Array (empty when it has none). */
export async function fetchTopology(index, what) {
  return new Uint32Array(await (await request(`api/topology/${index}/${what}`)).arrayBuffer());
}

const VIEWS = { f32: Float32Array, u8: Uint8Array, u32: Uint32Array, u64: BigUint64Array };

/**
 * Decodes a frame packet into {frame, time, bytes, objects: [{index, count, position, color?, size?, id?, ...}]}.
 * Arrays are typed views into the packet (no copies): one row a point, or one row a triangle for the
 * attributes marked `"per": "triangle"` (a soft body's stress and volume_ratio), which give their `rows`.
 * Throws an ApiError on a malformed packet.
 */
export function decodeFrame(buffer, expectedFrame) {
  const bad = (why) => new ApiError(`frame ${expectedFrame}: malformed frame packet (${why})`);
  if (buffer.byteLength < 8) throw bad('too short');
  const view = new DataView(buffer);
  if (view.getUint32(0, true) !== MAGIC) throw bad('no RSF1 magic');
  const headerLength = view.getUint32(4, true);
  const start = 8 + headerLength;
  if (start > buffer.byteLength || start % 8 !== 0) throw bad('header length');
  let header;
  try {
    header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 8, headerLength)));
  } catch (error) {
    throw bad(`header: ${error.message}`);
  }
  const objects = header.objects.map((entry) => {
    const out = { index: entry.index, count: entry.count };
    for (const [name, attr] of Object.entries(entry.attributes)) {
      const View = VIEWS[attr.dtype];
      if (!View) continue; // a type this page does not know: ignore the attribute
      const length = (attr.rows ?? entry.count) * attr.size;
      const offset = start + attr.offset;
      if (offset + length * View.BYTES_PER_ELEMENT > buffer.byteLength) throw bad(`${name} runs past the end`);
      out[name] = new View(buffer, offset, length);
      if (name === 'color') out.colorNormalized = attr.dtype === 'u8';
    }
    if (!out.position) throw bad('no positions');
    return out;
  });
  if (expectedFrame !== undefined && header.frame !== expectedFrame) throw bad(`it holds frame ${header.frame}`);
  return { frame: header.frame, time: header.time, objects, bytes: buffer.byteLength };
}

/** Frame `k`, fetched and decoded. */
export async function fetchFrame(k) {
  const buffer = await (await request(`api/frame/${k}`)).arrayBuffer();
  return decodeFrame(buffer, k);
}
