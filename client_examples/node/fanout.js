// Latest-wins fan-out of ticks to browsers, as the service does for its watchers: while a
// browser's socket has a backlog, a newer tick replaces the one waiting, and the events
// and awareness changes of the replaced tick ride on the newer one, so none are lost.

// The tick to keep waiting for a socket, given what was waiting (or null) and a new tick.
// Never changes its arguments: one tick object is shared by every browser.
export function supersede(waiting, tick) {
  if (!waiting) return tick;
  return {
    ...tick,
    events: [...waiting.events, ...tick.events],
    awareness: [...waiting.awareness, ...tick.awareness],
    skipped: (tick.skipped ?? 0) + (waiting.skipped ?? 0) + 1,
  };
}

// Sends `tick` to every socket that can take it now, keeps it (merged) for the others.
// `maxBacklogBytes`: a socket with more than this buffered waits.
export function fanOut(sockets, tick, maxBacklogBytes = 256 * 1024) {
  let shared = null; // the tick's JSON, made once for every socket without a merge
  for (const ws of sockets) {
    ws.pendingTick = supersede(ws.pendingTick, tick);
    if (ws.bufferedAmount >= maxBacklogBytes) continue;
    const text = ws.pendingTick === tick ? (shared ??= JSON.stringify(tick)) : JSON.stringify(ws.pendingTick);
    ws.send(text);
    ws.pendingTick = null;
  }
}
