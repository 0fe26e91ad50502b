// gazecast viewer: one world drawn from above and in perspective, from the bridge's
// WebSocket (client_examples/node/bridge.js). Each character is a VRM avatar posed by
// gazecast-client's VrmGaze, or with ?avatar=rig a capsule body, shoulders, head and two
// eyes (avatars.js), turned by the streamed angles down the chain (shoulders relative to the
// heading, head relative to the shoulders, eyes relative to the head), with a gaze ray to
// its fixation point. Conventions (docs/model.md): right-handed, +Y up, a character's
// +Z forward and +X to its left; yaw about +Y positive to the left, pitch positive up. In
// three.js that is rotation.y = yaw and rotation.x = -pitch, in 'YXZ' order.
//
// R35: what is drawn (the figures, the gaze rays, the focus glow, the eye-contact line) is
// each character's frame at display time from gazecast-client's FramePlayer, which
// interpolates between the ticks a little behind the newest; ?player=off draws the newest
// tick instead (for comparison). The side panel and the strip chart are readouts of the
// ticks as they arrive.
import * as THREE from 'three';
import { actionUnderWay, parseTargets, renderActions } from './actions.js';
import { Avatars, avatarChoice } from './avatars.js';
import { drawChart, recordSample } from './chart.js';
import { SOURCE_COLORS, short } from './common.js';
import { FramePlayer, connectBridge } from 'gazecast-client';
import { setupVr } from './vr.js';

const DEG = Math.PI / 180;
// The designer parameters of the paper's interface, with slider ranges inside the
// service's limits.
const SLIDERS = [
  ['glance_mean_s', 0.05, 3, 0.05],
  ['gaze_mean_s', 0.2, 8, 0.1],
  ['p_look_around', 0, 1, 0.05],
  ['p_random_location', 0, 1, 0.05],
  ['preferred_pitch_deg', -45, 20, 1],
  ['p_keep_preferred_pitch', 0, 1, 0.05],
  ['p_glance_near', 0, 1, 0.05],
  ['p_glance_far', 0, 1, 0.05],
  ['head_window_yaw_deg', 0, 60, 1],
  ['head_speed_deg_s', 20, 720, 10],
  ['shoulder_speed_deg_s', 10, 360, 5],
  ['peripheral_half_angle_deg', 10, 120, 1],
  // Lifelike eyes (R20-R25); the paper's eyes are blink rate 0, microsaccades and
  // refixations 0, head alignment 1, coordinated shifts 0.
  ['blink_rate_per_min', 0, 40, 1],
  ['blink_duration_s', 0.05, 1, 0.01],
  ['microsaccade_rate_hz', 0, 5, 0.1],
  ['refixation_range_deg', 0, 15, 0.5],
  ['head_alignment', 0, 1, 0.05],
  ['eye_margin_deg', 0, 30, 1],
  ['pursuit_max_deg_s', 10, 400, 5],
  ['coordinated_shifts', 0, 1, 1],
  // R41 Perception rate: peripheral perception a second (0: every tick, the paper's).
  ['perception_hz', 0, 60, 1],
];

const $ = (id) => document.getElementById(id);

// ---- page state, readable by tests and the console as window.gazecast ---------------------

const state = {
  connected: false,
  upstream: 'connecting',
  world: null,
  ticks: 0,
  lastTick: null,
  selected: null,
  frames: {}, // character id -> newest CharacterFrame (as the tick brought it)
  drawn: {}, // character id -> the frame drawn in the last display frame (R35: the player's)
  player: null, // R35: the FramePlayer the figures are drawn through (null with ?player=off)
  drawnFrames: 0, // display frames drawn
  drawnAtS: null, // the local time (performance.now() / 1000) the last one was drawn for
  bodies: {}, // character id -> { pose, at }
  profiles: {},
  awareness: {}, // character id -> Set of object ids
  objects: {}, // object id -> { state, at }
  events: [],
  lastReply: null,
  history: {}, // character id -> samples of the last CHART_SECONDS, for the strip chart
  blinksSeen: {}, // character id -> blinks seen (lids more than half shut)
  contactsDrawn: {}, // character id -> the partner its eye-contact line joins, or null
  actions: [], // R33: the actions under way (GetWorld's ActionState), in starting order
  actionNames: [], // R33: the world's defined actions
  actTargets: {}, // action -> the #act-target text last used with it
};
window.gazecast = state;

// R35: one player per stream of ticks; a new one at each hello (a new stream, perhaps from a
// restarted server whose clock begins again).
const usePlayer = new URLSearchParams(location.search).get('player') !== 'off';
const newPlayer = () => (state.player = usePlayer ? new FramePlayer() : null);
newPlayer();

// ---- the scene ---------------------------------------------------------------------------

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15181d);
scene.fog = new THREE.Fog(0x15181d, 25, 90);
scene.add(new THREE.HemisphereLight(0xdde6ff, 0x30281c, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(6, 12, -4);
scene.add(sun);
const ground = new THREE.Mesh(
  new THREE.PlaneGeometry(400, 400),
  new THREE.MeshStandardMaterial({ color: 0x22272f, roughness: 1 }),
);
ground.rotation.x = -Math.PI / 2;
scene.add(ground);
const grid = new THREE.GridHelper(400, 400, 0x39414d, 0x2a3038);
grid.position.y = 0.001;
scene.add(grid);

function makeView(containerId, camera) {
  const container = $(containerId);
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  container.appendChild(renderer.domElement);
  const view = { container, renderer, camera, zoom: 1 };
  const resize = () => {
    const { clientWidth: w, clientHeight: h } = container;
    renderer.setSize(w, h, false);
    if (camera.isPerspectiveCamera) camera.aspect = w / h;
    view.aspect = w / h;
    camera.updateProjectionMatrix();
  };
  new ResizeObserver(resize).observe(container);
  resize();
  return view;
}

// Top view: looking down, +Z up the screen, so a character's left (+X) is screen left.
const topCamera = new THREE.OrthographicCamera(-10, 10, 10, -10, 0.1, 200);
topCamera.up.set(0, 0, 1);
const topView = makeView('view-top', topCamera);
topView.zoom = 9; // half-height in metres
const perspectiveView = makeView('view-perspective', new THREE.PerspectiveCamera(50, 1, 0.05, 400));
// The perspective camera orbits the selected character; yaw 0 is straight behind it, and
// it starts in front and to one side, where an animator sees the face and the eyes.
const orbit = { yaw: 145 * DEG, pitch: 20 * DEG, distance: 5.5 };

const objectMeshes = new Map(); // id -> mesh
const characterRigs = new Map(); // id -> rig
// Issue 28: the characters' figures: VRM avatars (?avatar=URL, the panel's file picker, the
// sample by default) or the capsule rig (?avatar=rig).
const avatars = new Avatars(state, avatarChoice(location.search));
state.avatarOf = (id) => characterRigs.get(id)?.figure.vrm ?? null;

function objectMaterial(o) {
  const gold = o.interest >= 0.9 || (o.tags && Object.keys(o.tags).length > 0);
  return new THREE.MeshStandardMaterial({
    color: gold ? 0xd9a520 : o.occluder ? 0x8d8f94 : 0x6d8fb3,
    metalness: gold ? 0.6 : 0.05,
    roughness: gold ? 0.35 : 0.8,
    transparent: true,
  });
}

function upsertObject(o, at) {
  state.objects[o.id] = { state: o, at };
  let mesh = objectMeshes.get(o.id);
  const key = JSON.stringify(o.shape);
  if (!mesh || mesh.userData.shapeKey !== key) {
    if (mesh) scene.remove(mesh);
    const box = o.shape?.box;
    const geometry = box
      ? new THREE.BoxGeometry(2 * box.half_extents_m.x, 2 * box.half_extents_m.y, 2 * box.half_extents_m.z)
      : new THREE.SphereGeometry(o.shape?.sphere?.radius_m || 0.1, 32, 16);
    mesh = new THREE.Mesh(geometry, objectMaterial(o));
    mesh.userData = { objectId: o.id, shapeKey: key };
    objectMeshes.set(o.id, mesh);
    scene.add(mesh);
  }
}

function setObjects(objects, at) {
  const seen = new Set(objects.map((o) => o.id));
  for (const [id, mesh] of objectMeshes) {
    if (!seen.has(id)) {
      scene.remove(mesh);
      objectMeshes.delete(id);
      delete state.objects[id];
    }
  }
  for (const o of objects) upsertObject(o, at);
}

// Root (position, heading) > the figure, which the frames pose (avatars.js).
function makeRig(id, body) {
  const root = new THREE.Group();
  const figure = avatars.makeFigure(root, body, id);
  const rayMaterial = new THREE.LineBasicMaterial({ color: SOURCE_COLORS.undirected });
  const ray = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]), rayMaterial);
  ray.frustumCulled = false;
  scene.add(ray);
  const fixation = new THREE.Mesh(new THREE.SphereGeometry(0.05, 12, 8), new THREE.MeshBasicMaterial({ color: SOURCE_COLORS.undirected }));
  scene.add(fixation);
  const awareLines = new THREE.LineSegments(
    new THREE.BufferGeometry(),
    new THREE.LineBasicMaterial({ color: 0x9fb4cc, transparent: true, opacity: 0.16 }),
  );
  awareLines.frustumCulled = false;
  scene.add(awareLines);
  const halo = new THREE.Mesh(
    new THREE.RingGeometry(0.32, 0.38, 40),
    new THREE.MeshBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.6, side: THREE.DoubleSide }),
  );
  halo.rotation.x = -Math.PI / 2;
  halo.position.y = 0.01;
  root.add(halo);
  scene.add(root);
  // R28: a gold line between two faces holding eye contact (drawn by the lower id's rig).
  const contactLine = new THREE.Line(
    new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
    new THREE.LineBasicMaterial({ color: 0xffd54a }),
  );
  contactLine.frustumCulled = false;
  scene.add(contactLine);
  const rig = { id, root, figure, ray, fixation, awareLines, halo, contactLine };
  characterRigs.set(id, rig);
  return rig;
}

function setCharacters(characters, at) {
  const seen = new Set(characters.map((c) => c.character_id));
  for (const [id, rig] of characterRigs) {
    if (seen.has(id)) continue;
    for (const o of [rig.root, rig.ray, rig.fixation, rig.awareLines, rig.contactLine]) scene.remove(o);
    rig.figure.dispose();
    characterRigs.delete(id);
    delete state.bodies[id];
    delete state.frames[id];
    delete state.drawn[id];
    delete state.history[id];
    state.player?.forget(id);
  }
  for (const c of characters) {
    state.bodies[c.character_id] = { pose: c.body, at };
    state.profiles[c.character_id] = c.profile;
    state.awareness[c.character_id] = new Set(c.aware_of);
    if (!characterRigs.has(c.character_id)) makeRig(c.character_id, c.body);
  }
  refreshCharacterList();
}

// Dead reckoning between state messages: position + velocity * elapsed.
function reckon(position, velocity, at, now) {
  const dt = Math.min(2, (now - at) / 1000);
  return new THREE.Vector3(
    position.x + (velocity?.x ?? 0) * dt,
    position.y + (velocity?.y ?? 0) * dt,
    position.z + (velocity?.z ?? 0) * dt,
  );
}

// The frame to draw for a character at local time `now` [ms]: the player's (R35), or with
// ?player=off the newest tick's.
function frameToDraw(id, now) {
  return state.player ? state.player.sample(id, now / 1000) : (state.frames[id] ?? null);
}

function updateRig(rig, now) {
  const body = state.bodies[rig.id];
  if (!body) return;
  rig.root.position.copy(reckon(body.pose.position_m, body.pose.velocity_m_s, body.at, now));
  rig.root.rotation.y = body.pose.heading_deg * DEG;
  rig.halo.visible = rig.id === state.selected;
  rig.root.visible = !vrView?.hides(rig.id);
  // R40: in a headset, a character looking at the person looks at their eyes as they are now.
  const f = vrView ? vrView.eyeContact(frameToDraw(rig.id, now), body) : frameToDraw(rig.id, now);
  if (!f) return;
  state.drawn[rig.id] = f;
  rig.figure.pose(f, now);
  const color = SOURCE_COLORS[short(f.source, 'SOURCE_')] ?? SOURCE_COLORS.unspecified;
  const from = rig.figure.eyeMidpoint(new THREE.Vector3());
  const to = new THREE.Vector3(f.fixation_m.x, f.fixation_m.y, f.fixation_m.z);
  rig.ray.geometry.setFromPoints([from, to]);
  const partner = f.eye_contact ? characterRigs.get(f.eye_contact) : null;
  rig.contactLine.visible = Boolean(partner) && rig.id < f.eye_contact;
  if (rig.contactLine.visible) {
    // Over the two heads, so the gaze rays (which join the same eyes) do not hide it.
    const mine = new THREE.Vector3(), other = new THREE.Vector3();
    rig.figure.faceCentre(mine);
    partner.figure.faceCentre(other);
    const above = new THREE.Vector3(0, 0.2, 0);
    rig.contactLine.geometry.setFromPoints([mine.add(above), other.add(above)]);
  }
  state.contactsDrawn[rig.id] = rig.contactLine.visible ? f.eye_contact : null;
  rig.ray.material.color.setHex(color);
  rig.fixation.position.copy(to);
  rig.fixation.material.color.setHex(color);
  // The selected character's awareness list, faintly: a line to each object it knows of.
  const aware = rig.id === state.selected ? [...(state.awareness[rig.id] ?? [])] : [];
  const points = [];
  for (const id of aware) {
    const mesh = objectMeshes.get(id);
    if (mesh) points.push(from, mesh.position);
  }
  setLinePoints(rig.awareLines, points);
}

// three's setFromPoints writes into the geometry's buffer, which keeps its size (more points
// are cut off with a console warning, fewer leave the old ones drawn): a line whose number of
// points changes gets a new geometry.
function setLinePoints(line, points) {
  if (line.geometry.getAttribute('position')?.count !== points.length) {
    line.geometry.dispose();
    line.geometry = new THREE.BufferGeometry();
  }
  line.geometry.setFromPoints(points);
}

function updateObjects(now) {
  const focus = state.drawn[state.selected]; // the focus glow goes with the drawn gaze ray
  const focusId = focus?.focus?.kind === 'FOCUS_KIND_OBJECT' ? focus.focus.object_id : null;
  const aware = state.awareness[state.selected] ?? new Set();
  const focusColor = SOURCE_COLORS[short(focus?.source, 'SOURCE_')] ?? 0;
  for (const [id, mesh] of objectMeshes) {
    const o = state.objects[id];
    mesh.position.copy(reckon(o.state.position_m, o.state.velocity_m_s, o.at, now));
    mesh.material.emissive.setHex(id === focusId ? focusColor : 0x000000);
    mesh.material.emissiveIntensity = id === focusId ? 0.8 : 0;
    mesh.material.opacity = aware.has(id) || id === focusId ? 1 : 0.55;
  }
  // What stands between the perspective camera and the selected character is see-through.
  const rig = characterRigs.get(state.selected);
  if (!rig) return;
  const camera = perspectiveView.camera.position;
  const head = rig.root.position.clone().setY(1.4);
  const toHead = head.clone().sub(camera);
  const blocker = new THREE.Raycaster(camera, toHead.clone().normalize(), 0, toHead.length());
  for (const hit of blocker.intersectObjects([...objectMeshes.values()], false)) {
    hit.object.material.opacity = 0.18;
  }
}

function placeCameras() {
  const rig = characterRigs.get(state.selected);
  const centre = rig ? rig.root.position.clone() : new THREE.Vector3(0, 0, 10);
  const h = topView.zoom;
  Object.assign(topCamera, { left: -h * topView.aspect, right: h * topView.aspect, top: h, bottom: -h });
  topCamera.updateProjectionMatrix();
  // Centred a little ahead of the character, so more of where it walks is in view.
  const heading = rig ? rig.root.rotation.y : 0;
  const ahead = { x: centre.x + Math.sin(heading) * h * 0.35, z: centre.z + Math.cos(heading) * h * 0.35 };
  topCamera.position.set(ahead.x, 60, ahead.z);
  topCamera.lookAt(ahead.x, 0, ahead.z);
  const target = centre.clone().setY(1.2);
  const camera = perspectiveView.camera;
  const yaw = (rig ? rig.root.rotation.y : 0) + Math.PI + orbit.yaw;
  camera.position.set(
    target.x + orbit.distance * Math.cos(orbit.pitch) * Math.sin(yaw),
    target.y + orbit.distance * Math.sin(orbit.pitch),
    target.z + orbit.distance * Math.cos(orbit.pitch) * Math.cos(yaw),
  );
  camera.lookAt(target);
}

// The face close-up: a camera 0.6 m in front of the selected character's shoulders (so the
// head is seen turning), at eye height, looking at the face (the avatar's eyes; the rig's
// head).
const faceView = makeView('face', new THREE.PerspectiveCamera(28, 1, 0.05, 50));
function placeFaceCamera() {
  const rig = characterRigs.get(state.selected);
  if (!rig) return;
  const eyes = rig.figure.faceCentre(new THREE.Vector3());
  const heading = rig.root.rotation.y + rig.figure.shoulderYaw();
  faceView.camera.position.set(eyes.x + 0.6 * Math.sin(heading), eyes.y + 0.04, eyes.z + 0.6 * Math.cos(heading));
  faceView.camera.lookAt(eyes.x, eyes.y - 0.01, eyes.z);
}

function render() {
  const now = performance.now(); // the same for every character (the player's clock, R35)
  for (const rig of characterRigs.values()) updateRig(rig, now);
  state.drawnFrames += 1;
  state.drawnAtS = now / 1000;
  updateObjects(now);
  placeCameras();
  placeFaceCamera();
  topView.renderer.render(scene, topCamera);
  if (vrView?.presenting) {
    vrView.render(); // the headset's views, and its pose to the bridge
  } else {
    perspectiveView.renderer.render(scene, perspectiveView.camera);
  }
  faceView.renderer.render(scene, faceView.camera);
  // The chart: the ticks as they arrived (a readout, not the player's frames).
  state.chart = drawChart($('chart'), state.history[state.selected] ?? []) ?? state.chart;
}


// ---- the side panel ------------------------------------------------------------------------

function refreshCharacterList() {
  const select = $('character');
  const ids = [...characterRigs.keys()];
  if (select.options.length !== ids.length || ids.some((id, i) => select.options[i].value !== id)) {
    select.replaceChildren(...ids.map((id) => new Option(id, id)));
  }
  if (!ids.includes(state.selected)) {
    const wanted = new URLSearchParams(location.search).get('character');
    selectCharacter(ids.includes(wanted) ? wanted : (ids[0] ?? null));
  }
  select.value = state.selected ?? '';
}

function selectCharacter(id) {
  state.selected = id;
  $('character').value = id ?? '';
  buildSliders();
  renderEvents();
  renderActions(state);
}

const fmt = (v) => (v ?? 0).toFixed(1);

// The panel reads the newest tick (a readout of the data; the views draw the player's frames).
function renderPanel() {
  const f = state.frames[state.selected];
  if (!f) return;
  const source = short(f.source, 'SOURCE_');
  const focus = f.focus.kind === 'FOCUS_KIND_OBJECT'
    ? f.focus.object_id
    : f.focus.kind === 'FOCUS_KIND_CHARACTER'
      ? `${f.focus.character_id} (${short(f.focus.part, 'CHARACTER_PART_') || 'eyes'})`
      : short(f.focus.kind, 'FOCUS_KIND_');
  $('focus').textContent = focus;
  $('source').textContent = source;
  $('source').className = `chip ${source}`;
  $('lookclass').textContent = short(f.look, 'LOOK_CLASS_');
  $('phase').textContent = short(f.phase, 'PHASE_');
  $('eyes').textContent = `${fmt((f.left_eye.yaw_deg + f.right_eye.yaw_deg) / 2)}° / ${fmt(f.left_eye.pitch_deg)}°`;
  $('head').textContent = `${fmt(f.head.yaw_deg)}° / ${fmt(f.head.pitch_deg)}°`;
  $('shoulders').textContent = `${fmt(f.shoulder_yaw_deg)}°`;
  // R28: whom it looks at, with whom it holds eye contact, who looks at it.
  $('social').textContent = f.looking_at ? `${f.looking_at}${f.eye_contact ? ' · eye contact' : ''}` : '–';
  $('lookedby').textContent = f.looked_at_by?.length ? f.looked_at_by.join(', ') : '–';
  $('lids').textContent = f.has_lids
    ? `${(f.left_lid_closure ?? 0).toFixed(2)} / ${(f.right_lid_closure ?? 0).toFixed(2)}`
    : 'none (paper eyes)';
  $('collisions').textContent = f.collisions.length
    ? f.collisions.map((c) => `${c.object_id} in ${c.ttc_s.toFixed(1)} s`).join(', ')
    : 'none';
}

// A labelled range input that sends `change(value)` once the user pauses.
function sliderRow(name, [min, max, step], value, change) {
  const row = document.createElement('label');
  row.className = 'slider';
  const input = Object.assign(document.createElement('input'), { type: 'range', min, max, step, name });
  input.value = value;
  const output = document.createElement('output');
  output.textContent = Number(input.value).toFixed(2);
  let timer = null;
  input.addEventListener('input', () => {
    output.textContent = Number(input.value).toFixed(2);
    clearTimeout(timer);
    timer = setTimeout(() => change(Number(input.value)), 120);
  });
  row.append(Object.assign(document.createElement('span'), { textContent: name }), output, input);
  return row;
}

// R32: the high-level traits, 0.5 until set (README "Traits" lists what each moves).
const TRAITS = ['curiosity', 'shyness', 'alertness', 'sociability'];

function buildSliders() {
  const profile = state.profiles[state.selected] ?? {};
  $('profile').replaceChildren(
    ...SLIDERS.map(([name, ...range]) => sliderRow(name, range, profile[name] ?? range[0],
      (v) => setProfile(state.selected, { [name]: v }))),
  );
  $('traits').replaceChildren(
    ...TRAITS.map((name) => sliderRow(name, [0, 1, 0.05], profile.traits?.[name] ?? 0.5,
      (v) => setProfile(state.selected, { traits: { [name]: v } }))),
  );
}

// The event log, newest first: { text, character (absent: every character's), t, event }.
function logEvents(...entries) {
  if (entries.length === 0) return;
  for (const entry of entries) state.events.unshift(entry);
  state.events.length = Math.min(state.events.length, 200);
  renderEvents();
}

function renderEvents() {
  const list = state.events
    .filter((e) => !e.character || e.character === state.selected)
    .slice(0, 60)
    .map((e) => {
      const li = document.createElement('li');
      li.innerHTML = `${e.t != null ? `${e.t.toFixed(2)}s ` : ''}<b></b>`;
      li.querySelector('b').textContent = e.text;
      return li;
    });
  $('events').replaceChildren(...list);
}

// ---- talking to the bridge -----------------------------------------------------------------

// gazecast-client's client of the bridge's protocol: it decodes the ticks (compact or full)
// and gives each request's reply as a promise. It reconnects a second after a close.
const bridge = connectBridge(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`, { reconnectMs: 1000 });

// R36, R40: the viewer in a headset ("Enter VR"); null until set up.
let vrView = null;
setupVr({ renderer: perspectiveView.renderer, scene, state, bridge, button: $('enter-vr') })
  .then((v) => (vrView = v))
  .catch((error) => console.error('vr:', error));
bridge.on('pose_error', (m) => logEvents({ text: `tracked pose: ${m.error}` }));

// A request from the menu (glance, gaze, monitor, purge) for a character and an object.
async function request(kind, character, object) {
  const reply = await bridge.request({ kind, character, object });
  state.lastReply = reply;
  let text;
  if (!reply.ok) text = `${kind} ${object}: ${reply.error}`;
  else if (kind === 'purge') text = `purge ${object}: removed ${reply.result.removed}`;
  else {
    const o = reply.result.outcome;
    text = `${kind} ${object}: ${short(o.outcome, 'OUTCOME_')}`;
    if (o.outcome === 'OUTCOME_REJECTED') text += ` (${short(o.reason, 'REASON_')})`;
    if (o.outcome === 'OUTCOME_LOCK_BUSY') text += ` (held by ${o.holder_request_id})`;
  }
  logEvents({ text, character, t: state.lastTick?.t_s });
  return reply;
}
state.request = request;
// R26: a look at another character's eyes (for tests and the console).
state.lookAtCharacter = async (kind, character, other) => {
  const reply = await bridge.request({ kind, character, target_character: other });
  state.lastReply = reply;
  return reply;
};

async function setProfile(character, profile) {
  const reply = await bridge.profile({ character, profile });
  state.lastReply = reply;
  if (reply.ok) state.profiles[character] = reply.result.profile;
  else logEvents({ text: `profile: ${reply.error}`, character });
  return reply;
}
state.setProfile = setProfile;

// R29: one conversation of every character, the selected one speaking; its requests are
// the requester conversation:viewer-chat, which the bridge watches.
const CONVERSATION = 'viewer-chat';
async function talk(action) {
  const reply = await bridge.conversation({
    action, conversation: CONVERSATION,
    members: Object.keys(state.frames), speaker: state.selected,
  });
  state.lastReply = reply;
  if (!reply.ok) logEvents({ text: `conversation: ${reply.error}` });
  else state.speaker = action === 'end' ? null : state.selected;
  $('speaker').textContent = state.speaker ? `${state.speaker} speaks` : '–';
  return reply;
}
state.talk = talk;
$('talk-start').addEventListener('click', () => talk('start'));
$('talk-speaker').addEventListener('click', () => talk('speaker'));
$('talk-end').addEventListener('click', () => talk('end'));

// R33: an action on the selected character (at its start the object fills the target named
// first in `targets`); its own events go to viewer-act, which the bridge watches.
async function act(op, action, object = null, targets = '') {
  const message = { op, character: state.selected, action };
  if (op === 'start') Object.assign(message, { object, ...parseTargets(targets) });
  const reply = await bridge.action(message);
  state.lastReply = reply;
  const what = `${op} ${action}${object ? ` on ${object}` : ''}`;
  const text = reply.ok ? `${what} (tick ${reply.result.applies_at_tick})` : `${what}: ${reply.error}`;
  logEvents({ text, character: message.character, t: state.lastTick?.t_s });
  return reply;
}
state.act = act;
$('act-start').addEventListener('click', () => {
  $('menu').hidden = true;
  const [action, targets] = [$('act-action').value, $('act-target').value];
  state.actTargets[action] = targets; // kept for the next start of this action
  act('start', action, $('menu').dataset.object, targets);
});
$('act-action').addEventListener('change', () => ($('act-target').value = state.actTargets[$('act-action').value] ?? ''));
// Advance and stop: the selected character's newest action under way, else the menu's.
$('act-advance').addEventListener('click', () => act('advance', actionUnderWay(state) || $('act-action').value));
$('act-stop').addEventListener('click', () => act('stop', actionUnderWay(state) || $('act-action').value));
state.select = selectCharacter;

function onMessage(m) {
  const now = performance.now();
  if (m.type === 'status') {
    state.upstream = m.upstream;
  } else if (m.type === 'hello' || m.type === 'state') {
    if (m.type === 'hello') newPlayer();
    state.world = m.world;
    setObjects(m.objects, now);
    setCharacters(m.characters, now);
    state.actions = m.actions ?? [];
    state.actionNames = m.action_names ?? [];
    renderActions(state);
  } else if (m.type === 'tick') {
    state.ticks += 1;
    state.lastTick = m;
    const { frames, awareness } = m; // decoded by the bridge client, compact or full
    // R35: the player takes each frame with its tick's server time and its arrival here.
    const tS = Number.isFinite(m.t_s) ? m.t_s : m.tick / (state.world?.tick_hz || 60);
    for (const f of frames) {
      state.frames[f.character_id] = f;
      state.player?.push(f, tS, now / 1000);
      recordSample(state, f, tS);
    }
    for (const a of awareness) {
      const set = (state.awareness[a.character_id] ??= new Set());
      if (a.aware) set.add(a.object_id);
      else set.delete(a.object_id);
    }
    logEvents(
      ...m.events.map((e) => {
        const reason = e.reason !== 'REASON_UNSPECIFIED' ? ` ${short(e.reason, 'REASON_')}` : '';
        // R33: an action's own events have no request id: ACTION or ACTION/PERIOD instead.
        const name = e.request_id || [e.action_id, e.period].filter(Boolean).join('/');
        return {
          text: `${name} ${short(e.event, 'EVENT_KIND_')}${reason}`,
          character: e.character_id,
          t: e.tick / (state.world?.tick_hz || 60),
          event: e,
        };
      }),
    );
    renderPanel();
  }
  const world = state.world ? `${state.world.world_id} · tick ${state.lastTick?.tick ?? '–'}` : '';
  $('status').textContent = `${state.connected ? 'connected' : 'disconnected'} · ${state.upstream} ${world ? '· ' + world : ''}`;
}

function listenToBridge() {
  bridge.on('open', () => (state.connected = true));
  for (const type of ['status', 'hello', 'state', 'tick']) bridge.on(type, onMessage);
  bridge.on('error', (error) => logEvents({ text: `bridge: ${error.message}` }));
  bridge.on('close', () => {
    state.connected = false;
    $('status').textContent = 'disconnected from the bridge; retrying…';
  });
}

// ---- clicking objects: the paper's menu ----------------------------------------------------

const raycaster = new THREE.Raycaster();
function objectAt(view, event) {
  const rect = view.renderer.domElement.getBoundingClientRect();
  const pointer = new THREE.Vector2(
    ((event.clientX - rect.left) / rect.width) * 2 - 1,
    -((event.clientY - rect.top) / rect.height) * 2 + 1,
  );
  raycaster.setFromCamera(pointer, view.camera);
  const hit = raycaster.intersectObjects([...objectMeshes.values()], false)[0];
  return hit?.object.userData.objectId ?? null;
}

// Where an object is drawn in a view, in page pixels (for tests and tools).
state.screenPositionOf = (objectId, which = 'top') => {
  const view = which === 'top' ? topView : perspectiveView;
  const mesh = objectMeshes.get(objectId);
  if (!mesh) return null;
  const p = mesh.position.clone().project(view.camera);
  const rect = view.renderer.domElement.getBoundingClientRect();
  return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
};

function openMenu(objectId, x, y) {
  const menu = $('menu');
  menu.dataset.object = objectId;
  $('menu-title').textContent = `${state.selected} → ${objectId}`;
  menu.style.left = `${x}px`;
  menu.style.top = `${y}px`;
  menu.hidden = false;
}

for (const view of [topView, perspectiveView]) {
  const canvas = view.renderer.domElement;
  let down = null;
  canvas.addEventListener('pointerdown', (e) => (down = { x: e.clientX, y: e.clientY, yaw: orbit.yaw, pitch: orbit.pitch }));
  canvas.addEventListener('pointermove', (e) => {
    if (!down || view !== perspectiveView || !(e.buttons & 1)) return;
    orbit.yaw = down.yaw - (e.clientX - down.x) * 0.008;
    orbit.pitch = Math.max(-0.1, Math.min(1.45, down.pitch + (e.clientY - down.y) * 0.006));
  });
  canvas.addEventListener('pointerup', (e) => {
    const moved = down && Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4;
    down = null;
    if (moved) return;
    const id = objectAt(view, e);
    if (id && state.selected) openMenu(id, e.clientX, e.clientY);
    else $('menu').hidden = true;
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const factor = Math.exp(e.deltaY * 0.001);
    if (view === topView) topView.zoom = Math.max(2, Math.min(80, topView.zoom * factor));
    else orbit.distance = Math.max(1.5, Math.min(60, orbit.distance * factor));
  }, { passive: false });
}

$('menu').addEventListener('click', (e) => {
  const kind = e.target.dataset?.kind;
  if (!kind) return;
  $('menu').hidden = true;
  request(kind, state.selected, $('menu').dataset.object);
});
$('character').addEventListener('change', (e) => selectCharacter(e.target.value));

listenToBridge();
// The perspective view's renderer drives the loop: the window's frames, or in a headset the
// session's (WebXR gives a page in immersive mode no other).
perspectiveView.renderer.setAnimationLoop(render);
