// VrmGaze: a gazecast frame on a VRM avatar loaded by @pixiv/three-vrm (VRM 1.0 and 0.x), as
// R35's "VRM avatars" asks (docs/model.md):
//
//   VrmGaze.apply(vrm, frame);  // each render, with the frame the FramePlayer gives
//   vrm.update(delta);          // three-vrm moves the raw bones and the expressions
//
// `frame` is the bridge's JSON frame (snake_case: head.yaw_deg, left_eye.pitch_deg,
// shoulder_yaw_deg, left_lid_closure, ...). gazecast's angles form a chain: the shoulders
// relative to the body's heading, the head relative to the shoulders, each eye relative to
// the head; yaw turns left (about +Y), pitch looks up. Placing the body (position, heading)
// is the caller's.
//
// What moves (three-vrm's normalized humanoid bones, whose rest pose is the identity):
// - upperChest (else chest, else spine) turns by the shoulder yaw;
// - neck and head share the head's rotation: the neck takes NECK_SHARE (0.4) of it and the
//   head the rest, both as powers of the one rotation, so together they are exactly the
//   frame's head yaw and pitch (and head.roll_deg, about the face's forward axis, where a
//   tracked head has it); an avatar without a neck turns its head by all of it;
// - the eyes go through the avatar's own lookAt. vrm.lookAt.yaw/pitch become the mean of the
//   two eyes (in three-vrm's terms: pitch positive down). With a lookAt of type "bone" each
//   eye bone is then set on its own from its own angles, through the avatar's range maps as
//   the VRM 1.0 lookAt spec's table has them (yaw outward: rangeMapHorizontalOuter, inward:
//   Inner; up: rangeMapVerticalUp, down: Down). (three-vrm 3.x's own bone applier takes the
//   up map for looking down and the down map for looking up; the spec is followed here.)
//   With a lookAt of type "expression" three-vrm's applier turns the mean gaze into
//   lookLeft/Right/Up/Down through the range maps at vrm.update(). Without a lookAt, eye
//   bones are turned by the angles themselves;
// - the lids: blinkLeft and blinkRight from left_lid_closure and right_lid_closure, or,
//   where the avatar has only blink, blink from their mean.
// VrmGaze owns the lookAt: it turns off lookAt.autoUpdate, so a lookAt.target does not
// override the frames.
//
// VRM 0.x avatars face -Z in their own frame (three-vrm's VRMUtils.rotateVRM0 turns the
// scene, not the bones), so their pitch (and roll) axis is reversed; yaw is about +Y either
// way. No `import 'three'`: the quaternions and Eulers come from the avatar's own bones.

const DEG = Math.PI / 180;

/** The neck's share of the head's rotation relative to the shoulders; the head has the rest. */
export const NECK_SHARE = 0.4;

// +1 when the model faces +Z (VRM 1.0), -1 when it faces -Z (VRM 0.x).
function facingOf(vrm) {
  if (vrm.meta?.metaVersion === '0') return -1;
  if (vrm.meta?.metaVersion === '1') return 1;
  return (vrm.lookAt?.faceFront?.z ?? 1) < 0 ? -1 : 1;
}

const finite = (v) => (Number.isFinite(v) ? v : 0);
const clamp01 = (v) => Math.min(1, Math.max(0, finite(v)));

// A range map (three-vrm's VRMLookAtRangeMap, or its JSON) on an angle's size, in degrees.
function mapAngle(rangeMap, degrees) {
  const size = Math.abs(degrees);
  let out = size;
  if (typeof rangeMap?.map === 'function') out = rangeMap.map(size);
  else if (rangeMap) out = rangeMap.outputScale * Math.min(1, size / rangeMap.inputMaxValue);
  return Math.sign(degrees) * out;
}

/**
 * An eye bone's yaw and pitch (degrees, gazecast's senses) for the eye's angles, through the
 * lookAt's range maps (the VRM 1.0 lookAt table): `side` 'left' or 'right'.
 */
export function eyeBoneAngles(rangeMaps, side, yawDeg, pitchDeg) {
  const outward = side === 'left' ? yawDeg > 0 : yawDeg < 0;
  const horizontal = outward ? rangeMaps?.rangeMapHorizontalOuter : rangeMaps?.rangeMapHorizontalInner;
  const vertical = pitchDeg > 0 ? rangeMaps?.rangeMapVerticalUp : rangeMaps?.rangeMapVerticalDown;
  return { yaw: mapAngle(horizontal, yawDeg), pitch: mapAngle(vertical, pitchDeg) };
}

// A scratch Euler and Quaternion per avatar, made from its own bones' classes.
const scratch = new WeakMap();
function scratchFor(vrm, node) {
  let s = scratch.get(vrm);
  if (!s) {
    s = { euler: node.rotation.clone(), quaternion: node.quaternion.clone() };
    scratch.set(vrm, s);
  }
  return s;
}

// A joint's rotation for yaw, pitch (and roll) in gazecast's order: yaw, then pitch, then roll.
function setYawPitch(target, euler, facing, yawDeg, pitchDeg, rollDeg = 0) {
  euler.set(-facing * pitchDeg * DEG, yawDeg * DEG, facing * rollDeg * DEG, 'YXZ');
  if (target.isQuaternion) return target.setFromEuler(euler);
  target.rotation.copy(euler);
  return target;
}

function applyBody(vrm, frame, facing, neckShare) {
  const bone = (name) => vrm.humanoid?.getNormalizedBoneNode(name) ?? null;
  const head = bone('head');
  if (!head) return;
  const { euler, quaternion } = scratchFor(vrm, head);
  const shoulders = bone('upperChest') ?? bone('chest') ?? bone('spine');
  if (shoulders) setYawPitch(shoulders, euler, facing, finite(frame.shoulder_yaw_deg), 0);
  const h = frame.head ?? {};
  const total = setYawPitch(quaternion, euler, facing, finite(h.yaw_deg), finite(h.pitch_deg), finite(h.roll_deg));
  const neck = bone('neck');
  // Powers of one rotation about one axis: neck * head is `total` exactly.
  const share = neck ? neckShare : 0;
  if (neck) neck.quaternion.identity().slerp(total, share);
  head.quaternion.identity().slerp(total, 1 - share);
}

function applyEyes(vrm, frame, facing) {
  const left = frame.left_eye ?? {}, right = frame.right_eye ?? {};
  const eyes = { left: [finite(left.yaw_deg), finite(left.pitch_deg)], right: [finite(right.yaw_deg), finite(right.pitch_deg)] };
  const lookAt = vrm.lookAt;
  const eyeBones = {
    left: vrm.humanoid?.getNormalizedBoneNode('leftEye') ?? null,
    right: vrm.humanoid?.getNormalizedBoneNode('rightEye') ?? null,
  };
  const setEyeBones = (rangeMaps) => {
    for (const side of ['left', 'right']) {
      const node = eyeBones[side];
      if (!node) continue;
      const { yaw, pitch } = eyeBoneAngles(rangeMaps, side, ...eyes[side]);
      setYawPitch(node, scratchFor(vrm, node).euler, facing, yaw, pitch);
    }
  };
  if (!lookAt) {
    if (!eyeBones.left && !eyeBones.right) return 'none';
    setEyeBones(null);
    return 'bones';
  }
  lookAt.autoUpdate = false;
  lookAt.yaw = (eyes.left[0] + eyes.right[0]) / 2;
  lookAt.pitch = -(eyes.left[1] + eyes.right[1]) / 2; // three-vrm: pitch positive looks down
  const applier = lookAt.applier;
  if (applier?.constructor?.type === 'bone' && (eyeBones.left || eyeBones.right)) {
    // Let three-vrm apply its mean now, so its own pass in vrm.update() has nothing left to
    // do and the per-eye rotations below are what the raw eye bones get.
    lookAt.update(0);
    setEyeBones(applier);
    return 'bone';
  }
  return applier?.constructor?.type ?? 'lookAt'; // three-vrm applies it at vrm.update()
}

function applyLids(vrm, frame) {
  const expressions = vrm.expressionManager;
  if (!expressions) return 'none';
  const left = clamp01(frame.left_lid_closure), right = clamp01(frame.right_lid_closure);
  if (expressions.getExpression('blinkLeft') && expressions.getExpression('blinkRight')) {
    expressions.setValue('blinkLeft', left);
    expressions.setValue('blinkRight', right);
    if (expressions.getExpression('blink')) expressions.setValue('blink', 0);
    return 'blinkLeft/blinkRight';
  }
  if (expressions.getExpression('blink')) {
    expressions.setValue('blink', (left + right) / 2);
    return 'blink';
  }
  return 'none';
}

/**
 * Poses `vrm` (a three-vrm VRM) by `frame` (a gazecast JSON frame). Call vrm.update(delta)
 * after it. options.neckShare: the neck's part of the head's rotation (default NECK_SHARE).
 * Returns how it was applied: { eyes: 'bone' | 'expression' | 'bones' | 'none', lids:
 * 'blinkLeft/blinkRight' | 'blink' | 'none' }.
 */
function apply(vrm, frame, { neckShare = NECK_SHARE } = {}) {
  if (!vrm || !frame) return { eyes: 'none', lids: 'none' };
  const facing = facingOf(vrm);
  applyBody(vrm, frame, facing, neckShare);
  const eyes = applyEyes(vrm, frame, facing);
  const lids = applyLids(vrm, frame);
  return { eyes, lids };
}

export const VrmGaze = Object.freeze({ apply, eyeBoneAngles, NECK_SHARE });
