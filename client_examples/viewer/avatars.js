// The viewer's characters as figures (issue 28, R35 "VRM avatars"): a VRM avatar posed by
// gazecast-client's VrmGaze (the sample avatar, avatars/sample.vrm, by default; the page's
// ?avatar=URL or a file from the side panel's picker), or, with ?avatar=rig, the capsule rig
// the viewer drew before. Each figure sits under its character's root (position, heading) and
// answers the same questions: pose(frame), where its eyes are (the gaze ray starts there),
// where its face is (the close-up looks there) and how far its shoulders have turned.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';
import { VrmGaze } from 'gazecast-client';

const DEG = Math.PI / 180;
export const SAMPLE_AVATAR = 'avatars/sample.vrm';
// The sample stands in VRM's T-pose; the viewer lowers the arms (normalized bones, so any
// avatar's arms go down the same way).
const ARMS_DOWN_DEG = 72;

/** What the page asks for: ?avatar=rig, ?avatar=URL, or the sample. */
export function avatarChoice(search) {
  const wanted = new URLSearchParams(search).get('avatar');
  if (wanted === 'rig') return { kind: 'rig', url: null };
  return { kind: 'vrm', url: wanted || SAMPLE_AVATAR };
}

// ---- the capsule rig: root > shoulders (yaw) > head (yaw, pitch) > eyes (yaw, pitch) --------

function part(geometry, color, parent, position = [0, 0, 0]) {
  const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color, roughness: 0.7 }));
  mesh.position.set(...position);
  parent.add(mesh);
  return mesh;
}

class CapsuleFigure {
  constructor(root, body) {
    const eyeHeight = body.eye_height_m || 1.65;
    const ipd = body.ipd_m || 0.064;
    this.object = new THREE.Group();
    root.add(this.object);
    part(new THREE.CapsuleGeometry(0.2, eyeHeight - 0.75, 6, 16), 0x4f6d8f, this.object, [0, (eyeHeight - 0.35) / 2 + 0.05, 0]);
    this.shoulders = new THREE.Group();
    this.shoulders.position.y = eyeHeight - 0.27;
    this.object.add(this.shoulders);
    part(new THREE.BoxGeometry(0.5, 0.1, 0.18), 0x6a8bb0, this.shoulders);
    part(new THREE.BoxGeometry(0.08, 0.06, 0.08), 0xf0b080, this.shoulders, [0, 0.02, 0.1]); // chest mark
    this.head = new THREE.Group();
    this.head.rotation.order = 'YXZ';
    this.head.position.y = 0.27;
    this.shoulders.add(this.head);
    part(new THREE.SphereGeometry(0.11, 24, 16), 0xe8c4a0, this.head);
    part(new THREE.ConeGeometry(0.028, 0.07, 12), 0xd9a988, this.head, [0, -0.025, 0.12]).rotation.x = Math.PI / 2;
    this.eyes = [+1, -1].map((side) => {
      const eye = new THREE.Group();
      eye.rotation.order = 'YXZ';
      eye.position.set((side * ipd) / 2, 0.01, 0.085);
      this.head.add(eye);
      part(new THREE.SphereGeometry(0.026, 16, 12), 0xffffff, eye);
      part(new THREE.SphereGeometry(0.013, 12, 8), 0x1b3a5c, eye, [0, 0, 0.019]);
      return eye;
    });
    // R20: an upper lid over each eye, a skin-coloured cap a little larger than the eyeball,
    // swung down over the front as the lid closes.
    this.lids = this.eyes.map((eye) => {
      const lid = new THREE.Group();
      lid.position.copy(eye.position);
      this.head.add(lid);
      part(new THREE.SphereGeometry(0.0285, 18, 10, 0, 2 * Math.PI, 0, Math.PI / 2), 0xd9a988, lid)
        .material.side = THREE.DoubleSide;
      return lid;
    });
  }

  // Shoulders relative to the heading, head to the shoulders, eyes to the head: in three.js,
  // rotation.y = yaw and rotation.x = -pitch, in 'YXZ' order.
  pose(f) {
    this.shoulders.rotation.y = f.shoulder_yaw_deg * DEG;
    this.head.rotation.set(-f.head.pitch_deg * DEG, f.head.yaw_deg * DEG, 0);
    const eyeAngles = [f.left_eye, f.right_eye];
    this.eyes.forEach((eye, i) => eye.rotation.set(-eyeAngles[i].pitch_deg * DEG, eyeAngles[i].yaw_deg * DEG, 0));
    // Open, the cap sits tilted back over the top of the eye; shut, it covers the front.
    const closures = [f.left_lid_closure ?? 0, f.right_lid_closure ?? 0];
    this.lids.forEach((lid, i) => (lid.rotation.x = (-70 + 160 * closures[i]) * DEG));
  }

  eyeMidpoint(target) {
    this.eyes[0].getWorldPosition(target);
    return target.add(this.eyes[1].getWorldPosition(new THREE.Vector3())).multiplyScalar(0.5);
  }

  faceCentre(target) {
    return this.head.getWorldPosition(target);
  }

  shoulderYaw() {
    return this.shoulders.rotation.y;
  }

  dispose() {
    this.object.removeFromParent();
  }
}

// ---- VRM avatars ----------------------------------------------------------------------------

// Parses GLB bytes into a three-vrm VRM, turned to face +Z (VRM 0.x faces -Z).
async function parseVrm(bytes, path) {
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  const gltf = await loader.parseAsync(bytes, path);
  const vrm = gltf.userData.vrm;
  if (!vrm) throw new Error('not a VRM file (no VRMC_vrm or VRM extension)');
  VRMUtils.removeUnnecessaryVertices(gltf.scene);
  VRMUtils.combineSkeletons(gltf.scene);
  VRMUtils.rotateVRM0(vrm);
  // Skinned meshes keep their bind-pose bounds; the avatars are few, so draw them always.
  vrm.scene.traverse((o) => (o.frustumCulled = false));
  return vrm;
}

// A character wearing `vrm` (parsed for it alone).
class VrmFigure {
  constructor(root, body, id, library, vrm) {
    this.id = id;
    this.library = library;
    this.eyeHeight = body.eye_height_m || 1.65;
    this.object = new THREE.Group(); // scaled so the avatar's eyes are at the body's eye height
    root.add(this.object);
    this.vrm = vrm;
    this.frame = null;
    this.lastPose = null;
    const facing = vrm.meta?.metaVersion === '0' ? -1 : 1;
    const arm = (name) => vrm.humanoid.getNormalizedBoneNode(name);
    arm('leftUpperArm')?.rotation.set(0, 0, -facing * ARMS_DOWN_DEG * DEG);
    arm('rightUpperArm')?.rotation.set(0, 0, facing * ARMS_DOWN_DEG * DEG);
    vrm.update(0);
    vrm.scene.updateMatrixWorld(true);
    const eyes = this.avatarEyes(new THREE.Vector3());
    this.object.scale.setScalar(eyes.y > 0.1 ? this.eyeHeight / eyes.y : 1);
    this.object.add(vrm.scene);
  }

  pose(f, now) {
    this.frame = f;
    const dt = this.lastPose == null ? 0 : Math.min(0.1, (now - this.lastPose) / 1000);
    this.lastPose = now;
    const how = VrmGaze.apply(this.vrm, f);
    this.vrm.update(dt);
    this.library.posed(this.id, f, how);
  }

  // The avatar's eye midpoint in the world: its eye bones, else its lookAt's point, else the
  // head bone.
  avatarEyes(target) {
    const humanoid = this.vrm.humanoid;
    const left = humanoid.getRawBoneNode('leftEye'), right = humanoid.getRawBoneNode('rightEye');
    if (left && right) {
      left.getWorldPosition(target);
      return target.add(right.getWorldPosition(new THREE.Vector3())).multiplyScalar(0.5);
    }
    if (this.vrm.lookAt) return this.vrm.lookAt.getLookAtWorldPosition(target);
    return humanoid.getRawBoneNode('head').getWorldPosition(target);
  }

  eyeMidpoint(target) {
    return this.avatarEyes(target);
  }

  faceCentre(target) {
    return this.eyeMidpoint(target);
  }

  shoulderYaw() {
    return (this.frame?.shoulder_yaw_deg ?? 0) * DEG;
  }

  dispose() {
    this.object.removeFromParent();
    VRMUtils.deepDispose(this.vrm.scene);
  }
}

// A character's figure as the viewer holds it: a capsule rig or a VRM avatar, which the page
// can swap (a file chosen, a load that failed) without the viewer knowing.
class CharacterFigure {
  constructor(root, body, id, library) {
    Object.assign(this, { root, body, id, library });
    this.inner = null;
    this.frame = null;
    this.generation = 0;
  }

  useRig() {
    this.generation += 1;
    this.replace(new CapsuleFigure(this.root, this.body));
  }

  // Parses the source's bytes into this character's own VRM; until it is in, the old figure
  // stays. Resolves once worn; rejects (keeping the old figure) if the file is no avatar.
  async useVrm(source) {
    const generation = (this.generation += 1);
    const vrm = await parseVrm(await source.bytes, source.path);
    if (generation !== this.generation || this.disposed) {
      VRMUtils.deepDispose(vrm.scene);
      return false;
    }
    this.replace(new VrmFigure(this.root, this.body, this.id, this.library, vrm));
    return true;
  }

  replace(figure) {
    this.inner?.dispose();
    this.inner = figure;
    if (this.frame) this.pose(this.frame, performance.now());
  }

  pose(f, now) {
    this.frame = f;
    this.inner?.pose(f, now);
  }

  eyeMidpoint(target) {
    return this.inner ? this.inner.eyeMidpoint(target) : this.root.getWorldPosition(target).setY(this.body.eye_height_m || 1.65);
  }

  faceCentre(target) {
    return this.inner ? this.inner.faceCentre(target) : this.eyeMidpoint(target);
  }

  shoulderYaw() {
    return this.inner ? this.inner.shoulderYaw() : (this.frame?.shoulder_yaw_deg ?? 0) * DEG;
  }

  /** The VRM it wears, or null (the rig, or still loading). */
  get vrm() {
    return this.inner?.vrm ?? null;
  }

  dispose() {
    this.disposed = true;
    this.inner?.dispose();
    this.library.figures.delete(this);
  }
}

/**
 * The page's avatars: which kind, the bytes every character's avatar is parsed from, and
 * what tests read on window.gazecast (`state.avatar`: kind, url, status, the ids wearing it,
 * error; `state.posed[id]`: the frame last put on that character's VRM and how VrmGaze
 * applied it).
 */
export class Avatars {
  constructor(state, choice) {
    this.state = state;
    this.figures = new Set();
    state.posed = {};
    state.avatar = { kind: choice.kind, url: choice.url, status: 'rig', loaded: [], error: null };
    this.source = choice.kind === 'vrm' ? this.fetchSource(choice.url) : null;
    if (this.source) state.avatar.status = 'loading';
    document.getElementById('avatar-file')?.addEventListener('change', (event) => {
      const file = event.target.files?.[0];
      if (file) this.useFile(file);
    });
    this.report();
  }

  fetchSource(url) {
    const absolute = new URL(url, location.href).href;
    const bytes = fetch(absolute).then((response) => {
      if (!response.ok) throw new Error(`HTTP ${response.status}`);
      return response.arrayBuffer();
    });
    bytes.catch(() => {}); // reported by each figure's load
    return { bytes, path: THREE.LoaderUtils.extractUrlBase(absolute), name: url };
  }

  /** The figure of a new character, under its `root` (position, heading). */
  makeFigure(root, body, id) {
    const figure = new CharacterFigure(root, body, id, this);
    this.figures.add(figure);
    this.dress(figure);
    return figure;
  }

  // The source's avatar on one figure, or the rig when there is no source or it fails.
  dress(figure) {
    const { state } = this;
    const source = this.source;
    if (!source) {
      figure.useRig();
      return;
    }
    figure.useVrm(source).then((worn) => {
      if (!worn || this.source !== source) return;
      if (!state.avatar.loaded.includes(figure.id)) state.avatar.loaded.push(figure.id);
      state.avatar.status = 'loaded';
      this.report();
    }).catch((error) => {
      if (this.source !== source) return;
      state.avatar.status = 'failed';
      state.avatar.error = String(error?.message ?? error);
      console.error(`avatar ${source.name}: ${state.avatar.error}; drawing the capsule rig`);
      if (!figure.inner) figure.useRig();
      this.report();
    });
  }

  /** The side panel's file picker: every character takes the chosen file's avatar. */
  useFile(file) {
    this.source = { bytes: file.arrayBuffer(), path: '', name: file.name };
    Object.assign(this.state.avatar, { kind: 'vrm', url: file.name, status: 'loading', loaded: [], error: null });
    this.report();
    for (const figure of this.figures) this.dress(figure);
  }

  posed(id, frame, how) {
    this.state.posed[id] = { frame, how };
  }

  report() {
    const line = document.getElementById('avatar-status');
    if (!line) return;
    const { kind, url, status, error } = this.state.avatar;
    line.textContent = kind === 'rig' ? 'capsule rig' : `${url} · ${status}${error ? `: ${error}` : ''}`;
  }
}
