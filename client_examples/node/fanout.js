// Latest-wins fan-out of ticks to browsers, as the service does for its watchers: while a
// browser's socket has a backlog, a newer tick replaces the one waiting, and the events
// and awareness changes of the replaced tick ride on the newer one, so none are lost.
//
// A compact tick (its frames as FRAME_ENCODING_COMPACT changes, decoded in the browser)
// cannot be merged: a socket that misses one, or joins mid-stream, gets a resync tick
// instead: the relay's decoder state after the newest tick (tick[SNAPSHOT]()) and the
// awareness changes decoded (tick[AWARENESS]), after which the compact ticks apply again.

export const SNAPSHOT = Symbol('decoder snapshot after this tick');
export const AWARENESS = Symbol('awareness changes of this compact tick, decoded');

const awarenessOf = (tick) => (tick.compact ? tick[AWARENESS] : tick.awareness);

// The tick to keep waiting for a socket, given what was waiting (or null) and a new tick.
// Never changes its arguments: one tick object is shared by every browser.
export function supersede(waiting, tick) {
  if (!waiting) return tick;
  const merged = {
    ...tick,
    events: [...waiting.events, ...tick.events],
    awareness: [...awarenessOf(waiting), ...awarenessOf(tick)],
    skipped: (tick.skipped ?? 0) + (waiting.skipped ?? 0) + 1,
  };
  return tick.compact ? resync(merged, merged.awareness) : merged;
}

// A compact tick as a resync: the decoder state in place of the changes.
function resync(tick, awareness = tick[AWARENESS]) {
  return { ...tick, compact: null, resync: tick[SNAPSHOT](), awareness };
}

// Sends `tick` to every socket that can take it now, keeps it (merged) for the others.
// `maxBacklogBytes`: a socket with more than this buffered waits. A socket with
// `needsResync` set (new, or its relay's stream restarted) starts from a resync.
export function fanOut(sockets, tick, maxBacklogBytes = 256 * 1024) {
  let shared = null; // the tick's JSON, made once for every socket without a merge
  for (const ws of sockets) {
    if (ws.needsResync && tick.compact && !ws.pendingTick) {
      ws.pendingTick = resync(tick);
      ws.needsResync = false;
    } else {
      ws.pendingTick = supersede(ws.pendingTick, tick);
    }
    if (ws.bufferedAmount >= maxBacklogBytes) continue;
    const text = ws.pendingTick === tick ? (shared ??= JSON.stringify(tick)) : JSON.stringify(ws.pendingTick);
    ws.send(text);
    ws.pendingTick = null;
  }
}
