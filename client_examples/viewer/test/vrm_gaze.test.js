// VrmGaze (gazecast-client, R35 "VRM avatars") in Node on avatars three-vrm loads: the
// checked-in sample (VRM 1.0, bone lookAt), and variants the generator makes in memory (other
// range maps, VRM 0.x facing -Z, an expression-type lookAt, a blink-only face). Each test
// poses the avatar with a frame, lets three-vrm move the raw bones (vrm.update), and reads
// the drawn bones back: the angles between them must be the frame's, after the range maps.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';
import { VrmGaze } from 'gazecast-client/vrm_gaze.js';
import { buildSampleAvatar } from '../avatars/make_sample_avatar.mjs';

const DEG = Math.PI / 180;

// Loads GLB bytes with three-vrm, collecting its warnings.
async function load(bytes) {
  const warnings = [];
  const warn = console.warn;
  console.warn = (...args) => warnings.push(args.join(' '));
  try {
    const loader = new GLTFLoader();
    loader.register((parser) => new VRMLoaderPlugin(parser));
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
    const gltf = await loader.parseAsync(buffer, '');
    return { vrm: gltf.userData.vrm, warnings };
  } finally {
    console.warn = warn;
  }
}

// The yaw and pitch (degrees, gazecast's senses) of `child`'s forward in `parent`'s frame,
// for a model facing `facing` (+1: +Z, VRM 1.0; -1: -Z, VRM 0.x) with identity rest rotations.
function relativeYawPitch(parent, child, facing = 1) {
  parent.updateWorldMatrix(true, false);
  child.updateWorldMatrix(true, false);
  const p = parent.getWorldQuaternion(new THREE.Quaternion());
  const c = child.getWorldQuaternion(new THREE.Quaternion());
  const d = new THREE.Vector3(0, 0, facing).applyQuaternion(p.invert().multiply(c));
  const [x, z] = [facing * d.x, facing * d.z];
  return { yaw: Math.atan2(x, z) / DEG, pitch: Math.asin(Math.max(-1, Math.min(1, d.y))) / DEG };
}

const near = (actual, expected, tolerance, what) =>
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual.toFixed(3)}, expected ${expected.toFixed(3)}`);

const FRAME = {
  character_id: 'ann',
  shoulder_yaw_deg: 20,
  head: { yaw_deg: 30, pitch_deg: 12 },
  left_eye: { yaw_deg: 14, pitch_deg: -9 },
  right_eye: { yaw_deg: 8, pitch_deg: -9 },
  left_lid_closure: 0.3,
  right_lid_closure: 0.7,
};

function checkBody(vrm, frame, facing) {
  const raw = (name) => vrm.humanoid.getRawBoneNode(name);
  const shoulders = relativeYawPitch(raw('chest'), raw('upperChest'), facing);
  near(shoulders.yaw, frame.shoulder_yaw_deg, 0.01, 'upper chest yaw');
  const head = relativeYawPitch(raw('upperChest'), raw('head'), facing);
  near(head.yaw, frame.head.yaw_deg, 0.01, 'neck + head yaw');
  near(head.pitch, frame.head.pitch_deg, 0.01, 'neck + head pitch');
  // The neck carries its share of the turn, the head the rest.
  const neck = relativeYawPitch(raw('upperChest'), raw('neck'), facing);
  near(neck.yaw, VrmGaze.NECK_SHARE * frame.head.yaw_deg, 0.5, 'neck yaw');
}

function eyeAngles(vrm, facing) {
  const raw = (name) => vrm.humanoid.getRawBoneNode(name);
  return {
    left: relativeYawPitch(raw('head'), raw('leftEye'), facing),
    right: relativeYawPitch(raw('head'), raw('rightEye'), facing),
  };
}

test('the sample avatar loads without warnings and takes a frame: chest, neck + head, each eye, each lid', async () => {
  const { vrm, warnings } = await load(await readFile(new URL('../avatars/sample.vrm', import.meta.url)));
  assert.deepEqual(warnings, []);
  assert.equal(vrm.meta.metaVersion, '1');
  for (const bone of ['hips', 'spine', 'chest', 'upperChest', 'neck', 'head', 'leftEye', 'rightEye',
    'leftUpperArm', 'leftLowerArm', 'leftHand', 'rightUpperArm', 'rightLowerArm', 'rightHand',
    'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'rightUpperLeg', 'rightLowerLeg', 'rightFoot']) {
    assert.ok(vrm.humanoid.getRawBoneNode(bone), `bone ${bone}`);
  }
  assert.equal(vrm.lookAt.applier.constructor.type, 'bone');
  const how = VrmGaze.apply(vrm, FRAME);
  vrm.update(1 / 60);
  assert.deepEqual(how, { eyes: 'bone', lids: 'blinkLeft/blinkRight' });
  checkBody(vrm, FRAME, 1);
  // The sample's range maps are the identity within the eyes' reach.
  const eyes = eyeAngles(vrm, 1);
  near(eyes.left.yaw, 14, 0.01, 'left eye yaw');
  near(eyes.right.yaw, 8, 0.01, 'right eye yaw');
  near(eyes.left.pitch, -9, 0.01, 'left eye pitch');
  near(eyes.right.pitch, -9, 0.01, 'right eye pitch');
  // An eye turned left (+yaw) points to the avatar's left, +X in VRM 1.0.
  const gaze = new THREE.Vector3(0, 0, 1).applyQuaternion(vrm.humanoid.getRawBoneNode('leftEye').getWorldQuaternion(new THREE.Quaternion()));
  assert.ok(gaze.x > 0.5, `the eyes look to the avatar's left: ${gaze.x.toFixed(2)}`);
  const e = vrm.expressionManager;
  near(e.getValue('blinkLeft'), 0.3, 1e-6, 'blinkLeft');
  near(e.getValue('blinkRight'), 0.7, 1e-6, 'blinkRight');
  // The lids' morph targets: target 0 shuts the left lid, 1 the right.
  const face = vrm.scene.getObjectByName('Face');
  const influences = face.isMesh ? face.morphTargetInfluences : face.children[0].morphTargetInfluences;
  near(influences[0], 0.3, 1e-6, 'left lid morph');
  near(influences[1], 0.7, 1e-6, 'right lid morph');
  // vrm.lookAt reports the mean gaze, in three-vrm's senses (pitch positive down).
  near(vrm.lookAt.yaw, 11, 1e-9, 'lookAt yaw');
  near(vrm.lookAt.pitch, 9, 1e-9, 'lookAt pitch');
});

test('range maps: each eye outward and inward, up and down, by the VRM 1.0 table', async () => {
  const rangeMaps = {
    horizontalInner: { inputMaxValue: 40, outputScale: 20 },
    horizontalOuter: { inputMaxValue: 40, outputScale: 30 },
    verticalDown: { inputMaxValue: 30, outputScale: 25 },
    verticalUp: { inputMaxValue: 30, outputScale: 15 },
  };
  const { vrm, warnings } = await load(await buildSampleAvatar({ rangeMaps }));
  assert.deepEqual(warnings, []);
  const cases = [
    // [left yaw, right yaw, pitch] -> [left yaw, right yaw, pitch] on the bones
    [[20, 20, 10], [15, 10, 5]], // both left: the left eye outward, the right inward; up
    [[-20, -20, -12], [-10, -15, -10]], // both right; down
    [[60, -60, -45], [30, -30, -25]], // beyond the input range: clamped
  ];
  for (const [[ly, ry, p], [ely, ery, ep]] of cases) {
    VrmGaze.apply(vrm, { ...FRAME, left_eye: { yaw_deg: ly, pitch_deg: p }, right_eye: { yaw_deg: ry, pitch_deg: p } });
    vrm.update(1 / 60);
    const eyes = eyeAngles(vrm, 1);
    near(eyes.left.yaw, ely, 0.01, `left eye yaw for ${ly}`);
    near(eyes.right.yaw, ery, 0.01, `right eye yaw for ${ry}`);
    // Pitch after yaw in the eye's own frame: read it back through the same chain.
    near(eyes.left.pitch, ep, 0.01, `left eye pitch for ${p}`);
    near(eyes.right.pitch, ep, 0.01, `right eye pitch for ${p}`);
  }
});

test('VRM 0.x: the avatar faces -Z, and the chain, the eyes and the lids come out the same', async () => {
  const { vrm, warnings } = await load(await buildSampleAvatar({ vrm0: true }));
  assert.deepEqual(warnings, []);
  assert.equal(vrm.meta.metaVersion, '0');
  VrmGaze.apply(vrm, FRAME);
  vrm.update(1 / 60);
  checkBody(vrm, FRAME, -1);
  const eyes = eyeAngles(vrm, -1);
  near(eyes.left.yaw, 14, 0.01, 'left eye yaw');
  near(eyes.right.yaw, 8, 0.01, 'right eye yaw');
  near(eyes.left.pitch, -9, 0.01, 'left eye pitch');
  // Turned to face +Z as the viewer draws it, the head looks up and to the avatar's left.
  VRMUtils.rotateVRM0(vrm);
  const headForward = new THREE.Vector3(0, 0, -1).applyQuaternion(vrm.humanoid.getRawBoneNode('head').getWorldQuaternion(new THREE.Quaternion()));
  const yaw = FRAME.shoulder_yaw_deg + FRAME.head.yaw_deg;
  near(Math.atan2(headForward.x, headForward.z) / DEG, yaw, 0.01, 'head yaw in the world');
  near(Math.asin(headForward.y) / DEG, FRAME.head.pitch_deg, 0.01, 'head pitch in the world');
  near(vrm.expressionManager.getValue('blinkLeft'), 0.3, 1e-6, 'blinkLeft (blink_l)');
  near(vrm.expressionManager.getValue('blinkRight'), 0.7, 1e-6, 'blinkRight (blink_r)');
});

test('an expression-type lookAt: the mean gaze through lookLeft/Right/Up/Down and the range maps', async () => {
  const rangeMaps = {
    horizontalInner: { inputMaxValue: 40, outputScale: 1 },
    horizontalOuter: { inputMaxValue: 40, outputScale: 1 },
    verticalDown: { inputMaxValue: 20, outputScale: 1 },
    verticalUp: { inputMaxValue: 30, outputScale: 0.8 },
  };
  const { vrm, warnings } = await load(await buildSampleAvatar({ lookAtType: 'expression', rangeMaps }));
  assert.deepEqual(warnings, []);
  const e = vrm.expressionManager;
  // Eyes at 24 and 16 deg left (mean 20), 10 deg down.
  const how = VrmGaze.apply(vrm, { ...FRAME, left_eye: { yaw_deg: 24, pitch_deg: -10 }, right_eye: { yaw_deg: 16, pitch_deg: -10 } });
  vrm.update(1 / 60);
  assert.equal(how.eyes, 'expression');
  near(e.getValue('lookLeft'), 0.5, 1e-6, 'lookLeft');
  near(e.getValue('lookRight'), 0, 1e-6, 'lookRight');
  near(e.getValue('lookDown'), 0.5, 1e-6, 'lookDown');
  near(e.getValue('lookUp'), 0, 1e-6, 'lookUp');
  VrmGaze.apply(vrm, { ...FRAME, left_eye: { yaw_deg: -10, pitch_deg: 15 }, right_eye: { yaw_deg: -10, pitch_deg: 15 } });
  vrm.update(1 / 60);
  near(e.getValue('lookRight'), 0.25, 1e-6, 'lookRight');
  near(e.getValue('lookUp'), 0.4, 1e-6, 'lookUp');
  near(e.getValue('lookDown'), 0, 1e-6, 'lookDown');
});

test('an avatar with only a blink expression blinks by the mean of the lids', async () => {
  const { vrm, warnings } = await load(await buildSampleAvatar({ blinkOnly: true }));
  assert.deepEqual(warnings, []);
  const how = VrmGaze.apply(vrm, FRAME);
  vrm.update(1 / 60);
  assert.equal(how.lids, 'blink');
  near(vrm.expressionManager.getValue('blink'), 0.5, 1e-6, 'blink');
});

test('the generator is deterministic and the checked-in sample is its output', async () => {
  const [a, b] = [await buildSampleAvatar(), await buildSampleAvatar()];
  assert.deepEqual(Buffer.from(a), Buffer.from(b));
  const checkedIn = await readFile(new URL('../avatars/sample.vrm', import.meta.url));
  assert.ok(checkedIn.length < 200 * 1024, `sample.vrm is ${checkedIn.length} bytes`);
  assert.ok(Buffer.from(a).equals(checkedIn), 'avatars/sample.vrm is stale: run npm run avatar');
});
