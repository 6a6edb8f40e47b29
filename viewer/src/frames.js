// Streaming frames: each frame is fetched when it is needed, a few frames ahead of the playhead are fetched
// before they are needed, and a bounded cache (by bytes, least recently used first) keeps what was seen,
// so a bake of any size opens at once and memory stays flat.

import { fetchFrame } from './api.js';

export class FrameStore {
  /**
   * @param {number} frameCount frames in the bake
   * @param {object} options budgetBytes: cache size; minFrames: frames always kept (trail window + look-ahead);
   *   concurrency: requests in flight at once; load: (k) => Promise<frame> (tests may stub it)
   */
  constructor(frameCount, { budgetBytes = 256 * 2 ** 20, minFrames = 64, concurrency = 4, load = fetchFrame } = {}) {
    this.frameCount = frameCount;
    this.budgetBytes = budgetBytes;
    this.minFrames = minFrames;
    this.concurrency = concurrency;
    this.load = load;
    this.cache = new Map(); // k → frame, in least-recently-used-first order
    this.bytes = 0;
    this.pending = new Map(); // k → Promise<frame>
    this.queue = []; // prefetch requests waiting for a free slot
    this.active = 0;
    this.errors = new Map(); // k → Error, so playback does not hammer a broken frame
    this.stats = { fetched: 0, hits: 0, misses: 0, evicted: 0, failed: 0 };
  }

  /** The frame if it is in the cache (marks it recently used), else undefined. */
  peek(k) {
    const frame = this.cache.get(k);
    if (frame) {
      this.cache.delete(k);
      this.cache.set(k, frame);
    }
    return frame;
  }

  /** The error of frame `k` from its last attempt, if it failed. */
  error(k) {
    return this.errors.get(k);
  }

  /** Frame `k`: from the cache, or fetched now (ahead of queued prefetches). Rejects with the load error. */
  get(k, { retry = true } = {}) {
    const cached = this.peek(k);
    if (cached) {
      this.stats.hits += 1;
      return Promise.resolve(cached);
    }
    if (!retry && this.errors.has(k)) return Promise.reject(this.errors.get(k));
    this.stats.misses += 1;
    return this._start(k);
  }

  /** Queues frames `from`, `from + 1`, … (`count` of them, wrapping when `wrap`) to be fetched in the background. */
  prefetch(from, count, wrap = false) {
    for (let i = 0; i < count; i += 1) {
      let k = from + i;
      if (k >= this.frameCount) {
        if (!wrap) break;
        k %= this.frameCount;
      }
      if (this.cache.has(k) || this.pending.has(k) || this.errors.has(k) || this.queue.includes(k)) continue;
      this.queue.push(k);
    }
    this._pump();
  }

  /** Drops queued prefetches (after a jump, what was queued is no longer ahead). */
  cancelPrefetch() {
    this.queue.length = 0;
  }

  _start(k) {
    if (this.pending.has(k)) return this.pending.get(k);
    this.active += 1;
    const promise = this.load(k)
      .then((frame) => {
        this.errors.delete(k);
        this._insert(k, frame);
        this.stats.fetched += 1;
        return frame;
      })
      .catch((error) => {
        this.errors.set(k, error);
        this.stats.failed += 1;
        throw error;
      })
      .finally(() => {
        this.pending.delete(k);
        this.active -= 1;
        this._pump();
      });
    this.pending.set(k, promise);
    return promise;
  }

  _pump() {
    while (this.active < this.concurrency && this.queue.length > 0) {
      const k = this.queue.shift();
      if (this.cache.has(k) || this.pending.has(k)) continue;
      this._start(k).catch(() => {}); // a prefetch failure is remembered in this.errors and shown when reached
    }
  }

  _insert(k, frame) {
    if (this.cache.has(k)) return;
    this.cache.set(k, frame);
    this.bytes += frame.bytes;
    // Evict least recently used frames beyond the budget, but always keep minFrames.
    for (const [old, value] of this.cache) {
      if (this.bytes <= this.budgetBytes || this.cache.size <= this.minFrames) break;
      this.cache.delete(old);
      this.bytes -= value.bytes;
      this.stats.evicted += 1;
    }
  }
}
