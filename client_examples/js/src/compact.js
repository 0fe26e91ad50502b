// CompactDecoder: the frames of a FRAME_ENCODING_COMPACT Watch stream as full
// CharacterFrames, shaped as @grpc/proto-loader gives them (field names as in the .proto,
// enums as their names). One decoder per stream: it keeps what the stream sent before,
// since each message carries only the changes (the format: CompactFrames in
// proto/gazecast/v1/service.proto). No dependencies: the Node clients and the viewer (in the
// browser) share this file.

// The enums' names by number, as in types.proto (the Node test checks them against it).
export const ENUMS = {
  FocusKind: ['FOCUS_KIND_UNSPECIFIED', 'FOCUS_KIND_NONE', 'FOCUS_KIND_OBJECT', 'FOCUS_KIND_LOCATION',
    'FOCUS_KIND_LOCAL', 'FOCUS_KIND_CHARACTER'],
  Source: ['SOURCE_UNSPECIFIED', 'SOURCE_IMMEDIATE', 'SOURCE_MONITOR', 'SOURCE_UNDIRECTED', 'SOURCE_PERIPHERAL',
    'SOURCE_TRACKED'],
  LookClass: ['LOOK_CLASS_UNSPECIFIED', 'LOOK_CLASS_GLANCE', 'LOOK_CLASS_GAZE'],
  Phase: ['PHASE_UNSPECIFIED', 'PHASE_SHIFTING', 'PHASE_FIXATING'],
  CharacterPart: ['CHARACTER_PART_UNSPECIFIED', 'CHARACTER_PART_EYES', 'CHARACTER_PART_HEAD', 'CHARACTER_PART_BODY'],
};

const SCALAR_FIELDS = 22;
const LOOKED_AT_BY_BIT = 22;
const COLLISIONS_BIT = 23;
const HEAD_ROLL_BIT = 24; // R36: field 22, after the lists: head.roll_deg x100
const RADIANS = Math.PI / 180;

const num = (v) => Number(v); // int64 may come as a string or a Long-like object elsewhere

export class CompactDecoder {
  constructor() {
    this.ids = new Map(); // key -> id
    this.state = new Map(); // character key -> { v: [22 integers], lookedAtBy: [], collisions: [] }
  }

  // One message of the stream, { compact, tick: { tick } } as a WatchResponse comes (or
  // { compact, tick } as the bridge relays it): returns { frames, awareness } it carried.
  // Throws on a message that breaks the format.
  apply(message) {
    const m = message.compact ?? {};
    for (const [key, id] of Object.entries(m.ids ?? {})) this.ids.set(Number(key), id);
    for (const key of m.gone ?? []) this.state.delete(num(key));
    const records = (m.records ?? []).map(num);
    let at = 0;
    const next = () => {
      if (at >= records.length) throw new Error('compact frames: a record is cut short');
      return records[at++];
    };
    const frames = [];
    let key = -1;
    for (const maskValue of m.masks ?? []) {
      const mask = num(maskValue);
      key += next();
      if (key < 0 || mask < 0 || mask >= 1 << 25) throw new Error(`compact frames: bad key or mask at value ${at}`);
      let s = this.state.get(key);
      if (!s) this.state.set(key, (s = { v: new Array(SCALAR_FIELDS).fill(0), roll: 0, lookedAtBy: [], collisions: [] }));
      for (let f = 0; f < SCALAR_FIELDS; f++) if (mask & (1 << f)) s.v[f] += next();
      if (mask & (1 << LOOKED_AT_BY_BIT)) s.lookedAtBy = list(next, 1);
      if (mask & (1 << COLLISIONS_BIT)) s.collisions = list(next, 2);
      if (mask & (1 << HEAD_ROLL_BIT)) s.roll += next();
      frames.push(this.frame(key, s));
    }
    if (at !== records.length) throw new Error('compact frames: values left after the records');
    const a = (m.awareness ?? []).map(num);
    if (a.length % 3 !== 0) throw new Error('compact frames: awareness not in threes');
    const tick = num((typeof message.tick === 'object' ? message.tick?.tick : message.tick) ?? 0);
    const awareness = [];
    for (let i = 0; i < a.length; i += 3) {
      awareness.push({
        tick: tick - a[i],
        character_id: this.id(a[i + 1]),
        object_id: this.id(Math.floor(a[i + 2] / 2)),
        aware: a[i + 2] % 2 === 1,
      });
    }
    return { frames, awareness };
  }

  // The decoder's whole state, as plain data (a relay hands it to a late or lagging reader,
  // who restores it and then applies the stream's next messages).
  snapshot() {
    return {
      ids: Object.fromEntries(this.ids),
      state: [...this.state].map(([key, s]) => [key, s.v, s.lookedAtBy, s.collisions]),
    };
  }

  // Replaces the state with a snapshot's; returns every character's frame.
  restore(snapshot) {
    this.ids = new Map(Object.entries(snapshot.ids).map(([k, id]) => [Number(k), id]));
    this.state = new Map(snapshot.state.map(([key, v, lookedAtBy, collisions]) => [key, { v: [...v], lookedAtBy, collisions }]));
    return [...this.state].map(([key, s]) => this.frame(key, s));
  }

  id(key) {
    const id = this.ids.get(key);
    if (id === undefined) throw new Error(`compact frames: key ${key} has no id`);
    return id;
  }

  // Field numbers as in CompactFrames.
  frame(key, s) {
    const v = s.v;
    const kind = ENUMS.FocusKind[v[18] & 7];
    const yaw = (v[8] / 100) * RADIANS;
    const pitch = (v[11] / 100) * RADIANS;
    const eyes = (v[18] >> 15) & 3; // R38: 0 not tracked, 1 the model's, 2 the samples'
    const frame = {
      character_id: this.id(key),
      look_seq: v[17],
      focus: {
        kind,
        object_id: kind === 'FOCUS_KIND_OBJECT' ? this.id(v[19] - 1) : '',
        point_m: kind === 'FOCUS_KIND_NONE' ? null : { x: v[3] / 1000, y: v[5] / 1000, z: v[4] / 1000 },
        character_id: kind === 'FOCUS_KIND_CHARACTER' ? this.id(v[19] - 1) : '',
        part: ENUMS.CharacterPart[(v[18] >> 11) & 7],
      },
      source: ENUMS.Source[(v[18] >> 3) & 7],
      look: ENUMS.LookClass[(v[18] >> 6) & 3],
      phase: ENUMS.Phase[(v[18] >> 8) & 3],
      left_eye: { yaw_deg: v[6] / 100, pitch_deg: v[9] / 100 },
      right_eye: { yaw_deg: (v[6] + v[12]) / 100, pitch_deg: (v[9] + v[13]) / 100 },
      head: (v[18] >> 14) & 1
        ? { yaw_deg: v[7] / 100, pitch_deg: v[10] / 100, roll_deg: s.roll / 100 } // R36
        : { yaw_deg: v[7] / 100, pitch_deg: v[10] / 100 },
      shoulder_yaw_deg: v[14] / 100,
      gaze_dir: { x: Math.cos(pitch) * Math.sin(yaw), y: Math.sin(pitch), z: Math.cos(pitch) * Math.cos(yaw) },
      fixation_m: { x: v[0] / 1000, y: v[2] / 1000, z: v[1] / 1000 },
      collisions: pairs(s.collisions).map(([k, ms]) => ({ object_id: this.id(k), ttc_s: ms / 1000 })),
      left_lid_closure: v[15] / 1000,
      right_lid_closure: (v[15] + v[16]) / 1000,
      has_lids: ((v[18] >> 10) & 1) === 1,
      looking_at: v[20] > 0 ? this.id(v[20] - 1) : '',
      eye_contact: v[21] > 0 ? this.id(v[21] - 1) : '',
      looked_at_by: s.lookedAtBy.map((k) => this.id(k)),
    };
    if (eyes) frame.eyes_tracked = eyes === 2;
    return frame;
  }
}

function list(next, perEntry) {
  const count = next();
  if (!(count >= 0 && count <= 100000)) throw new Error('compact frames: bad list count');
  return Array.from({ length: count * perEntry }, next);
}

function pairs(values) {
  const out = [];
  for (let i = 0; i + 1 < values.length; i += 2) out.push([values[i], values[i + 1]]);
  return out;
}
