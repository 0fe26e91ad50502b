// connectBridge: the browser side of the bridge's WebSocket protocol (the protocol is the
// header comment of client_examples/node/bridge.js). It decodes every tick's frames, whether
// the bridge relays them full, as compact changes, or as a resync (the bridge's whole
// decoder state, after a gap), and answers each request with a promise of its reply.
//
//   const bridge = connectBridge('ws://127.0.0.1:8080/ws');   // Node 20: { WebSocket } from 'ws'
//   bridge.on('tick', (tick) => { for (const f of tick.frames) player.push(f, tick.t_s, now()); });
//   const reply = await bridge.request({ kind: 'glance', character: 'ann', object: 'cup' });
//
// Events: 'open', 'hello' and 'state' (the world, its objects and characters), 'tick' (the
// message with `frames` and `awareness` decoded), 'reply', 'status' (the bridge's upstream),
// 'error' (a tick that broke the compact format), 'close' ({ code, reason }).
import { CompactDecoder } from './compact.js';

const CONNECTING = 0;
const OPEN = 1;

// url: the bridge's WebSocket address (ws://HOST:PORT/ws). WebSocket: the constructor to use
// (default globalThis.WebSocket, as browsers have). reconnectMs: after a close, connect again
// this long after (0: do not); each new connection starts with a fresh decoder.
export function connectBridge(url, { WebSocket = globalThis.WebSocket, reconnectMs = 0 } = {}) {
  if (typeof WebSocket !== 'function') {
    throw new TypeError('connectBridge: no WebSocket here; pass one: connectBridge(url, { WebSocket })');
  }
  const listeners = new Map(); // event -> Set of listeners
  const pending = new Map(); // request id -> { resolve, reject }
  let queued = []; // messages asked for before the socket opened
  let nextId = 1;
  let socket = null;
  let decoder = null;
  let closedByUs = false;
  let reconnectTimer = null;

  function emit(event, value) {
    for (const listener of listeners.get(event) ?? []) listener(value);
  }

  function open() {
    decoder = new CompactDecoder(); // a new connection is resynced from scratch
    socket = new WebSocket(url);
    socket.addEventListener('open', () => {
      for (const text of queued) socket.send(text);
      queued = [];
      emit('open');
    });
    socket.addEventListener('message', (event) => onMessage(event.data));
    socket.addEventListener('close', (event) => {
      const error = new Error(`the bridge's socket closed (${event.code})`);
      for (const { reject } of pending.values()) reject(error);
      pending.clear();
      queued = [];
      emit('close', { code: event.code, reason: event.reason });
      if (!closedByUs && reconnectMs > 0) reconnectTimer = setTimeout(open, reconnectMs);
    });
    // A failed connection also closes; the close says so.
    socket.addEventListener('error', () => {});
  }

  function onMessage(data) {
    let m;
    try {
      m = JSON.parse(typeof data === 'string' ? data : data.toString());
    } catch {
      return; // the bridge sends only JSON
    }
    if (m.type === 'tick') {
      try {
        decodeTick(m);
      } catch (error) {
        emit('error', error);
        return;
      }
    } else if (m.type === 'reply') {
      const waiting = pending.get(m.id);
      pending.delete(m.id);
      waiting?.resolve(m);
    }
    emit(m.type, m);
  }

  // Compact ticks carry changes, or after a gap the bridge's whole decoder state (whose
  // awareness changes the bridge decoded); full ticks carry their frames as they are.
  function decodeTick(m) {
    if (m.resync) {
      m.frames = decoder.restore(m.resync);
    } else if (m.compact) {
      ({ frames: m.frames, awareness: m.awareness } = decoder.apply(m));
    }
    m.frames ??= [];
    m.awareness ??= [];
    m.events ??= [];
  }

  // One message with a fresh id; the promise settles with the bridge's reply to it (which
  // may say ok: false), or rejects if the socket closes first. Asked for while the socket
  // connects, it goes once it opens.
  function send(type, fields) {
    if (closedByUs || socket.readyState > OPEN) {
      return Promise.reject(new Error(`connectBridge: not connected to ${url}`));
    }
    const id = nextId++;
    const text = JSON.stringify({ ...fields, type, id });
    return new Promise((resolve, reject) => {
      pending.set(id, { resolve, reject });
      if (socket.readyState === CONNECTING) queued.push(text);
      else socket.send(text);
    });
  }

  open();
  return {
    // Listens to an event; returns a function that stops listening.
    on(event, listener) {
      if (!listeners.has(event)) listeners.set(event, new Set());
      listeners.get(event).add(listener);
      return () => listeners.get(event).delete(listener);
    },
    // { kind: 'glance'|'gaze'|'monitor'|'purge', character, object | target_character, priority?, interval_s? }
    request: (fields) => send('request', fields),
    // { character, profile: { gaze_mean_s: 2.5, ..., traits: { shyness: 0.9 } } } (R32)
    profile: (fields) => send('profile', fields),
    // { action: 'start'|'speaker'|'end', conversation, members?, speaker? } (R29)
    conversation: (fields) => send('conversation', fields),
    // { op: 'start'|'advance'|'stop', character, action, target_name?, object?, bindings? } (R33)
    action: (fields) => send('action', fields),
    // R36: { character, tracking: { head, eyes }, position: [x, y, z], heading_deg }: a person in
    // a headset joins as a tracked character (one that exists already is joined again).
    join: (fields) => send('join', fields),
    // R36: the headset's pose for `character` ({ t_s, head_position_m: [x, y, z],
    // head_orientation: [x, y, z, w], left_eye_dir?, right_eye_dir?, left_lid?, right_lid? }):
    // no reply; the bridge sends the latest once a tick, and a refusal comes as 'pose_error'.
    sendPose(character, pose) {
      if (socket?.readyState === OPEN) socket.send(JSON.stringify({ type: 'tracked_pose', character, pose }));
    },
    // Whether the socket is open now.
    get connected() {
      return socket?.readyState === OPEN;
    },
    // Closes the socket for good (no reconnection); requests waiting are rejected.
    close() {
      closedByUs = true;
      clearTimeout(reconnectTimer);
      queued = [];
      socket.close(1000, 'closed by the client');
    },
  };
}
