// Throttling for the UI: while the bake plays, the panel and the slider follow at most every `ms`
// milliseconds (a trailing call makes sure the last state is shown), so DOM work stays out of most frames.

/** `fn` wrapped to run at most once per `ms` while `busy()` is true, immediately otherwise. */
export function throttled(fn, ms, busy) {
  let last = 0;
  let timer = null;
  return (...args) => {
    const now = performance.now();
    if (!busy() || now - last >= ms) {
      last = now;
      if (timer !== null) {
        clearTimeout(timer);
        timer = null;
      }
      fn(...args);
      return;
    }
    if (timer === null) {
      timer = setTimeout(() => {
        timer = null;
        last = performance.now();
        fn(...args);
      }, ms - (now - last));
    }
  };
}
