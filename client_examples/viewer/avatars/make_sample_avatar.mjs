#!/usr/bin/env node
// The viewer's sample avatar (issue 28, R35 "VRM avatars"): a small stylised humanoid made
// here from ellipsoids, capsules and boxes, written as a VRM 1.0 file with
// @gltf-transform/core. No third-party model data: every vertex comes from this script.
//
//   node avatars/make_sample_avatar.mjs [OUT]   (npm run avatar; OUT: avatars/sample.vrm)
//
// What it has: every humanoid bone VRM 1.0 requires, plus shoulders, chest, upperChest, neck
// and both eyes; rigid meshes per bone (no skinning: each bone's node carries its part);
// the face mesh's upper lids as two morph targets bound to the expressions blinkLeft,
// blinkRight and blink; a lookAt of type "bone" whose range maps are the identity within the
// eyes' reach. The rest pose is the T-pose VRM asks for, with every local rotation the
// identity; the viewer lowers the arms after loading.
//
// buildSampleAvatar(options) also makes the variants the tests load (a VRM 0.x file, which
// faces -Z; an expression-type lookAt; other range maps; only a `blink` expression), so
// VrmGaze is tried on what users bring, not only on this avatar.
import { writeFile } from 'node:fs/promises';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Document, Extension, NodeIO } from '@gltf-transform/core';

const DEG = Math.PI / 180;
const here = dirname(fileURLToPath(import.meta.url));

// ---- the figure, in VRM 1.0's frame: metres, +Y up, facing +Z, its left at +X ----------------

// The skeleton: bone -> [parent, rest position in the model (not relative to the parent)].
const X_SHOULDER = 0.03, X_ARM = 0.16, X_ELBOW = 0.42, X_WRIST = 0.66, X_HIP = 0.09;
const Y_ARM = 1.37;
const EYE = { x: 0.032, y: 1.615, z: 0.086, radius: 0.022 }; // eye height 1.615, ipd 0.064
const BONES = {
  hips: [null, [0, 0.92, 0]],
  spine: ['hips', [0, 1.02, 0]],
  chest: ['spine', [0, 1.14, 0]],
  upperChest: ['chest', [0, 1.26, 0]],
  neck: ['upperChest', [0, 1.42, 0]],
  head: ['neck', [0, 1.5, 0]],
  leftEye: ['head', [EYE.x, EYE.y, EYE.z]],
  rightEye: ['head', [-EYE.x, EYE.y, EYE.z]],
  leftShoulder: ['upperChest', [X_SHOULDER, Y_ARM, 0]],
  leftUpperArm: ['leftShoulder', [X_ARM, Y_ARM, 0]],
  leftLowerArm: ['leftUpperArm', [X_ELBOW, Y_ARM, 0]],
  leftHand: ['leftLowerArm', [X_WRIST, Y_ARM, 0]],
  rightShoulder: ['upperChest', [-X_SHOULDER, Y_ARM, 0]],
  rightUpperArm: ['rightShoulder', [-X_ARM, Y_ARM, 0]],
  rightLowerArm: ['rightUpperArm', [-X_ELBOW, Y_ARM, 0]],
  rightHand: ['rightLowerArm', [-X_WRIST, Y_ARM, 0]],
  leftUpperLeg: ['hips', [X_HIP, 0.88, 0]],
  leftLowerLeg: ['leftUpperLeg', [X_HIP, 0.49, 0]],
  leftFoot: ['leftLowerLeg', [X_HIP, 0.08, 0]],
  rightUpperLeg: ['hips', [-X_HIP, 0.88, 0]],
  rightLowerLeg: ['rightUpperLeg', [-X_HIP, 0.49, 0]],
  rightFoot: ['rightLowerLeg', [-X_HIP, 0.08, 0]],
};

// sRGB colours; glTF's base colour factors are linear.
const COLOURS = {
  skin: 0xe8c4a0, hair: 0x3b2a21, shirt: 0x4f6d8f, trousers: 0x2f3a4a, shoes: 0x202226,
  eyeWhite: 0xf2f0ea, iris: 0x1b3a5c, pupil: 0x08090c, mouth: 0x9a4a44,
};

const HEAD = { centre: [0, 1.6, 0], radii: [0.095, 0.115, 0.105] };
// The upper lid: a shell over the eye, 1.25 eye radii out (so that, blended half-way, its
// chords stay outside the eyeball), from 8 deg below the top to its edge: 58 deg open,
// 124 deg shut (the iris spans 60-120 deg looking ahead).
const LID = { radius: 1.25 * EYE.radius, top: 8 * DEG, open: 58 * DEG, shut: 124 * DEG, halfWidth: 75 * DEG };

// The parts each bone carries: [material, shape, ...]. Positions in the model frame.
function bodyParts() {
  const parts = {
    hips: [['trousers', ellipsoid([0, 0.93, 0], [0.15, 0.11, 0.1], 16, 8)]],
    spine: [['shirt', ellipsoid([0, 1.08, 0], [0.14, 0.13, 0.095], 16, 8)]],
    chest: [['shirt', ellipsoid([0, 1.19, 0], [0.155, 0.14, 0.1], 16, 8)]],
    upperChest: [['shirt', ellipsoid([0, 1.3, 0], [0.17, 0.14, 0.105], 16, 8)]],
    neck: [['skin', capsule([0, 1.4, 0], [0, 1.53, 0], 0.04, 10, 3)]],
  };
  for (const [side, s] of [['left', 1], ['right', -1]]) {
    parts[`${side}Shoulder`] = [['shirt', ellipsoid([s * 0.15, Y_ARM, 0], [0.06, 0.055, 0.055], 10, 6)]];
    parts[`${side}UpperArm`] = [['shirt', capsule([s * X_ARM, Y_ARM, 0], [s * X_ELBOW, Y_ARM, 0], 0.045, 10, 3)]];
    parts[`${side}LowerArm`] = [['skin', capsule([s * X_ELBOW, Y_ARM, 0], [s * (X_WRIST - 0.02), Y_ARM, 0], 0.036, 10, 3)]];
    parts[`${side}Hand`] = [['skin', ellipsoid([s * (X_WRIST + 0.05), Y_ARM, 0], [0.055, 0.022, 0.042], 10, 6)]];
    parts[`${side}UpperLeg`] = [['trousers', capsule([s * X_HIP, 0.88, 0], [s * X_HIP, 0.49, 0], 0.065, 12, 3)]];
    parts[`${side}LowerLeg`] = [['trousers', capsule([s * X_HIP, 0.49, 0], [s * X_HIP, 0.1, 0], 0.05, 12, 3)]];
    parts[`${side}Foot`] = [['shoes', box([s * X_HIP, 0.04, 0.04], [0.045, 0.04, 0.1])]];
  }
  return parts;
}

// What the head carries beside the face mesh: hair, brows and mouth, which never move.
function headFeatureParts() {
  return [
    ['hair', ellipsoid([0, 1.605, -0.005], [0.101, 0.122, 0.111], 20, 10, { polarTo: 66 * DEG })],
    ['hair', ellipsoid([0, 1.6, -0.035], [0.097, 0.118, 0.085], 16, 8, { polarTo: 120 * DEG })],
    ['hair', box([EYE.x + 0.003, 1.647, 0.09], [0.017, 0.0035, 0.005])],
    ['hair', box([-EYE.x - 0.003, 1.647, 0.09], [0.017, 0.0035, 0.005])],
    ['mouth', box([0, 1.535, 0.083], [0.018, 0.0035, 0.004])],
  ];
}

// The face mesh: one skin primitive (head, nose, ears and both upper lids), whose two morph
// targets shut the left and the right lid.
function faceShape() {
  const shapes = [
    ellipsoid(HEAD.centre, HEAD.radii, 24, 14),
    ellipsoid([0, 1.585, 0.104], [0.013, 0.02, 0.018], 8, 6),
    ellipsoid([0.095, 1.6, 0], [0.012, 0.025, 0.018], 8, 6),
    ellipsoid([-0.095, 1.6, 0], [0.012, 0.025, 0.018], 8, 6),
  ];
  const base = merge(shapes);
  const lids = [1, -1].map((s) => lidShape([s * EYE.x, EYE.y, EYE.z]));
  const face = merge([base, lids[0].open, lids[1].open]);
  // Each target moves one lid's vertices from open to shut; the rest stay.
  const targets = [0, 1].map((which) => {
    const position = new Float32Array(face.position.length);
    const normal = new Float32Array(face.normal.length);
    let offset = base.position.length;
    for (let i = 0; i < which; i += 1) offset += lids[i].open.position.length;
    const { open, shut } = lids[which];
    for (let i = 0; i < open.position.length; i += 1) {
      position[offset + i] = shut.position[i] - open.position[i];
      normal[offset + i] = shut.normal[i] - open.normal[i];
    }
    return { position, normal };
  });
  return { ...face, targets };
}

// An eye, in its bone's frame (the eyeball's centre): white, iris and pupil, facing +Z.
function eyeParts() {
  return [
    ['eyeWhite', ellipsoid([0, 0, 0], [EYE.radius, EYE.radius, EYE.radius], 16, 10)],
    ['iris', cap(EYE.radius * 1.004, 30 * DEG, 16, 2)],
    ['pupil', cap(EYE.radius * 1.008, 13 * DEG, 12, 1)],
  ];
}

// ---- shapes: { position, normal, index } in plain arrays ----------------------------------

// Triangles are wound counter-clockwise seen from outside, by the vertex normals, so no shape
// has to get its winding right by hand.
function orient(position, normal, index) {
  for (let t = 0; t < index.length; t += 3) {
    const [a, b, c] = [index[t], index[t + 1], index[t + 2]];
    const p = (i, k) => position[3 * i + k];
    const u = [p(b, 0) - p(a, 0), p(b, 1) - p(a, 1), p(b, 2) - p(a, 2)];
    const v = [p(c, 0) - p(a, 0), p(c, 1) - p(a, 1), p(c, 2) - p(a, 2)];
    const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let facing = 0;
    for (const i of [a, b, c]) facing += n[0] * normal[3 * i] + n[1] * normal[3 * i + 1] + n[2] * normal[3 * i + 2];
    if (facing < 0) [index[t + 1], index[t + 2]] = [c, b];
  }
  return { position, normal, index };
}

// A grid of rows x columns vertices from point(row, column) -> [position, normal], closed
// round the columns when `wrap`.
function grid(rows, columns, point, wrap) {
  const position = [], normal = [], index = [];
  for (let r = 0; r < rows; r += 1) {
    for (let c = 0; c < columns; c += 1) {
      const [p, n] = point(r, c);
      position.push(...p);
      normal.push(...n);
    }
  }
  const across = wrap ? columns : columns - 1;
  for (let r = 0; r + 1 < rows; r += 1) {
    for (let c = 0; c < across; c += 1) {
      const next = (c + 1) % columns;
      const [a, b, d, e] = [r * columns + c, r * columns + next, (r + 1) * columns + c, (r + 1) * columns + next];
      index.push(a, d, b, b, d, e);
    }
  }
  return orient(position, normal, index);
}

const unit = (v) => {
  const length = Math.hypot(...v) || 1;
  return v.map((x) => x / length);
};

// An ellipsoid about +Y, from the top down to `polarTo` (a cap when less than 180 deg).
function ellipsoid(centre, radii, segments, rings, { polarTo = Math.PI } = {}) {
  return grid(rings + 1, segments, (r, c) => {
    const polar = (polarTo * r) / rings;
    const azimuth = (2 * Math.PI * c) / segments;
    const d = [Math.sin(polar) * Math.sin(azimuth), Math.cos(polar), Math.sin(polar) * Math.cos(azimuth)];
    const p = d.map((x, k) => centre[k] + radii[k] * x);
    return [p, unit(d.map((x, k) => x / radii[k]))];
  }, true);
}

// A capsule from a to b (along X or Y), radius r: a cylinder with a hemisphere at each end.
function capsule(a, b, radius, segments, capRings) {
  const axis = unit(b.map((x, k) => x - a[k]));
  // Two directions across the axis.
  const side = Math.abs(axis[1]) > 0.9 ? [1, 0, 0] : [0, 1, 0];
  const u = unit([axis[1] * side[2] - axis[2] * side[1], axis[2] * side[0] - axis[0] * side[2], axis[0] * side[1] - axis[1] * side[0]]);
  const w = [axis[1] * u[2] - axis[2] * u[1], axis[2] * u[0] - axis[0] * u[2], axis[0] * u[1] - axis[1] * u[0]];
  // Rings from a's pole to b's: angle from -90 deg (a's pole) to +90 deg (b's).
  const rings = [];
  for (let i = 0; i <= capRings; i += 1) rings.push([a, -90 + (90 * i) / capRings]);
  for (let i = 0; i <= capRings; i += 1) rings.push([b, (90 * i) / capRings]);
  return grid(rings.length, segments, (r, c) => {
    const [end, latitude] = rings[r];
    const azimuth = (2 * Math.PI * c) / segments;
    const across = Math.cos(latitude * DEG);
    const d = [0, 1, 2].map((k) => across * (Math.cos(azimuth) * u[k] + Math.sin(azimuth) * w[k]) + Math.sin(latitude * DEG) * axis[k]);
    return [end.map((x, k) => x + radius * d[k]), d];
  }, true);
}

// A box with flat faces.
function box(centre, half) {
  const position = [], normal = [], index = [];
  for (let axis = 0; axis < 3; axis += 1) {
    for (const sign of [1, -1]) {
      const [i, j] = [(axis + 1) % 3, (axis + 2) % 3];
      const start = position.length / 3;
      for (const [si, sj] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
        const p = [0, 0, 0];
        p[axis] = centre[axis] + sign * half[axis];
        p[i] = centre[i] + si * half[i];
        p[j] = centre[j] + sj * half[j];
        const n = [0, 0, 0];
        n[axis] = sign;
        position.push(...p);
        normal.push(...n);
      }
      index.push(start, start + 1, start + 2, start, start + 2, start + 3);
    }
  }
  return orient(position, normal, index);
}

// A spherical cap about +Z (the iris and pupil on the eyeball), half-angle `angle`.
function cap(radius, angle, segments, rings) {
  return grid(rings + 1, segments, (r, c) => {
    const polar = (angle * r) / rings;
    const azimuth = (2 * Math.PI * c) / segments;
    const d = [Math.sin(polar) * Math.cos(azimuth), Math.sin(polar) * Math.sin(azimuth), Math.cos(polar)];
    return [d.map((x) => radius * x), d];
  }, true);
}

// An upper lid over the eye at `centre`, open and shut: the same vertices, its rows spread
// from near the top of the eye down to the lid's edge.
function lidShape(centre) {
  const rows = 6, columns = 13;
  const at = (edge) => grid(rows, columns, (r, c) => {
    const polar = LID.top + ((edge - LID.top) * r) / (rows - 1);
    const azimuth = -LID.halfWidth + (2 * LID.halfWidth * c) / (columns - 1);
    const d = [Math.sin(polar) * Math.sin(azimuth), Math.cos(polar), Math.sin(polar) * Math.cos(azimuth)];
    return [d.map((x, k) => centre[k] + LID.radius * x), d];
  }, false);
  const open = at(LID.open);
  const shut = at(LID.shut);
  shut.index = open.index; // one topology: only the positions move
  return { open, shut };
}

function merge(shapes) {
  const out = { position: [], normal: [], index: [] };
  for (const s of shapes) {
    const base = out.position.length / 3;
    out.position.push(...s.position);
    out.normal.push(...s.normal);
    out.index.push(...s.index.map((i) => i + base));
  }
  return out;
}

// ---- the glTF document --------------------------------------------------------------------

// The VRM extension's JSON, written last, when the nodes have their indices (VRMC_vrm for
// VRM 1.0, VRM for 0.x: both are plain JSON on the root, which glTF-Transform has no
// types for).
function vrmExtension(name) {
  return class extends Extension {
    static EXTENSION_NAME = name;
    extensionName = name;
    describe = null; // (context) -> the extension's JSON
    read() {
      return this;
    }
    write(context) {
      const json = context.jsonDoc.json;
      json.extensions ??= {};
      json.extensions[name] = this.describe(context);
      return this;
    }
  };
}
const VrmcVrm = vrmExtension('VRMC_vrm');
const Vrm0 = vrmExtension('VRM');

function linear(hex) {
  const srgb = [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255].map((v) => v / 255);
  return srgb.map((c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4));
}

// Mirrors VRM 1.0's frame into 0.x's (facing -Z, the left at -X): a half turn about +Y.
const turn = (v) => [-v[0], v[1], -v[2]];

/**
 * The avatar as GLB bytes.
 * options.vrm0: write VRM 0.x (extension "VRM", facing -Z) instead of VRM 1.0;
 * options.lookAtType: 'bone' (default) or 'expression';
 * options.rangeMaps: { horizontalInner, horizontalOuter, verticalDown, verticalUp }, each
 *   { inputMaxValue, outputScale } (default: the identity up to 60 deg sideways, 45 up and down);
 * options.blinkOnly: bind the lids to `blink` alone (no blinkLeft/blinkRight).
 */
export async function buildSampleAvatar(options = {}) {
  const { vrm0 = false, lookAtType = 'bone', blinkOnly = false } = options;
  const rangeMaps = {
    horizontalInner: { inputMaxValue: 60, outputScale: 60 },
    horizontalOuter: { inputMaxValue: 60, outputScale: 60 },
    verticalDown: { inputMaxValue: 45, outputScale: 45 },
    verticalUp: { inputMaxValue: 45, outputScale: 45 },
    ...options.rangeMaps,
  };
  const frame = vrm0 ? turn : (v) => v;
  const doc = new Document();
  const buffer = doc.createBuffer();
  const materials = Object.fromEntries(Object.entries(COLOURS).map(([name, hex]) => [name,
    doc.createMaterial(name).setBaseColorFactor([...linear(hex), 1]).setMetallicFactor(0)
      .setRoughnessFactor(name.startsWith('eye') || name === 'iris' || name === 'pupil' ? 0.35 : 0.8)
      .setDoubleSided(name === 'skin')]));

  const accessor = (type, array) => doc.createAccessor().setType(type).setArray(array).setBuffer(buffer);
  // One primitive from a shape in the model frame, moved to be relative to `origin`.
  const primitive = (material, shape, origin) => {
    const position = new Float32Array(shape.position.length);
    const normal = new Float32Array(shape.normal.length);
    for (let i = 0; i < position.length; i += 3) {
      const p = frame([0, 1, 2].map((k) => shape.position[i + k] - origin[k]));
      const n = frame([0, 1, 2].map((k) => shape.normal[i + k]));
      position.set(p, i);
      normal.set(n, i);
    }
    return doc.createPrimitive().setMaterial(materials[material])
      .setAttribute('POSITION', accessor('VEC3', position))
      .setAttribute('NORMAL', accessor('VEC3', normal))
      .setIndices(accessor('SCALAR', new Uint16Array(shape.index)));
  };
  const meshOf = (name, parts, origin) => {
    const mesh = doc.createMesh(name);
    // Parts of one material share a primitive.
    const byMaterial = new Map();
    for (const [material, shape] of parts) byMaterial.set(material, [...(byMaterial.get(material) ?? []), shape]);
    for (const [material, shapes] of byMaterial) mesh.addPrimitive(primitive(material, merge(shapes), origin));
    return mesh;
  };

  const root = doc.createNode('Avatar');
  doc.createScene('Scene').addChild(root);
  const bones = {};
  for (const [bone, [parent, position]] of Object.entries(BONES)) {
    const offset = parent ? position.map((x, k) => x - BONES[parent][1][k]) : position;
    bones[bone] = doc.createNode(bone).setTranslation(frame(offset));
    (parent ? bones[parent] : root).addChild(bones[bone]);
  }
  const meshNodes = [];
  const attach = (bone, name, mesh) => {
    const node = doc.createNode(name).setMesh(mesh);
    bones[bone].addChild(node);
    meshNodes.push(node);
    return node;
  };
  for (const [bone, parts] of Object.entries(bodyParts())) attach(bone, `${bone}_mesh`, meshOf(`${bone}_mesh`, parts, BONES[bone][1]));
  attach('head', 'HeadFeatures', meshOf('HeadFeatures', headFeatureParts(), BONES.head[1]));
  for (const eye of ['leftEye', 'rightEye']) attach(eye, `${eye}_mesh`, meshOf(`${eye}_mesh`, eyeParts(), [0, 0, 0]));

  // The face and its lids' morph targets (target 0 shuts the left lid, 1 the right).
  const face = faceShape();
  const facePrimitive = primitive('skin', face, BONES.head[1]);
  const targetNames = ['lidLeftShut', 'lidRightShut'];
  face.targets.forEach((t, i) => {
    const turned = (array) => {
      const out = new Float32Array(array.length);
      for (let k = 0; k < array.length; k += 3) out.set(frame([array[k], array[k + 1], array[k + 2]]), k);
      return out;
    };
    facePrimitive.addTarget(doc.createPrimitiveTarget(targetNames[i])
      .setAttribute('POSITION', accessor('VEC3', turned(t.position)).setSparse(true))
      .setAttribute('NORMAL', accessor('VEC3', turned(t.normal)).setSparse(true)));
  });
  const faceNode = attach('head', 'Face', doc.createMesh('Face').addPrimitive(facePrimitive).setWeights([0, 0]));

  const lidBinds = { blinkLeft: [[0, 1]], blinkRight: [[1, 1]], blink: [[0, 1], [1, 1]] };
  const expressionNames = blinkOnly ? ['blink'] : ['blink', 'blinkLeft', 'blinkRight'];
  const lookExpressions = lookAtType === 'expression' ? ['lookUp', 'lookDown', 'lookLeft', 'lookRight'] : [];
  const headToEyes = [0, EYE.y - BONES.head[1][1], EYE.z];

  if (vrm0) {
    const ext = doc.createExtension(Vrm0);
    ext.describe = (context) => {
      const index = (node) => context.nodeIndexMap.get(node);
      const mesh = (node) => context.meshIndexMap.get(node.getMesh());
      const degreeMap = (m) => ({ curve: [0, 0, 0, 1, 1, 1, 1, 0], xRange: m.inputMaxValue, yRange: m.outputScale });
      const v0Preset = { blink: 'blink', blinkLeft: 'blink_l', blinkRight: 'blink_r', lookUp: 'lookup', lookDown: 'lookdown', lookLeft: 'lookleft', lookRight: 'lookright' };
      return {
        exporterVersion: 'gazecast make_sample_avatar',
        specVersion: '0.0',
        meta: {
          title: 'gazecast sample avatar', version: '1', author: 'gazecast', contactInformation: '', reference: '',
          allowedUserName: 'Everyone', violentUssageName: 'Disallow', sexualUssageName: 'Disallow',
          commercialUssageName: 'Allow', licenseName: 'CC0', otherPermissionUrl: '', otherLicenseUrl: '',
        },
        humanoid: {
          humanBones: Object.keys(BONES).map((bone) => ({ bone, node: index(bones[bone]), useDefaultValues: true })),
        },
        firstPerson: {
          firstPersonBone: index(bones.head),
          firstPersonBoneOffset: { x: 0, y: headToEyes[1], z: headToEyes[2] }, // three-vrm negates z
          meshAnnotations: [],
          lookAtTypeName: lookAtType === 'expression' ? 'BlendShape' : 'Bone',
          lookAtHorizontalInner: degreeMap(rangeMaps.horizontalInner),
          lookAtHorizontalOuter: degreeMap(rangeMaps.horizontalOuter),
          lookAtVerticalDown: degreeMap(rangeMaps.verticalDown),
          lookAtVerticalUp: degreeMap(rangeMaps.verticalUp),
        },
        blendShapeMaster: {
          blendShapeGroups: [...expressionNames, ...lookExpressions].map((name) => ({
            name, presetName: v0Preset[name], isBinary: false, materialValues: [],
            binds: (lidBinds[name] ?? []).map(([target, weight]) => ({ mesh: mesh(faceNode), index: target, weight: 100 * weight })),
          })),
        },
        secondaryAnimation: { boneGroups: [], colliderGroups: [] },
        materialProperties: Object.values(materials).map((m) => ({
          name: m.getName(), shader: 'VRM_USE_GLTFSHADER', renderQueue: 2000,
          floatProperties: {}, vectorProperties: {}, textureProperties: {}, keywordMap: {}, tagMap: {},
        })),
      };
    };
  } else {
    const ext = doc.createExtension(VrmcVrm);
    ext.describe = (context) => {
      const index = (node) => context.nodeIndexMap.get(node);
      const expression = (name) => ({
        morphTargetBinds: (lidBinds[name] ?? []).map(([target, weight]) => ({ node: index(faceNode), index: target, weight })),
        isBinary: false, overrideBlink: 'none', overrideLookAt: 'none', overrideMouth: 'none',
      });
      return {
        specVersion: '1.0',
        meta: {
          name: 'gazecast sample avatar',
          version: '1',
          authors: ['gazecast'],
          // The VRM Public License 1.0, which three-vrm requires by this exact identifier.
          licenseUrl: 'https://vrm.dev/licenses/1.0/',
          avatarPermission: 'everyone',
          allowExcessivelyViolentUsage: false,
          allowExcessivelySexualUsage: false,
          commercialUsage: 'corporation',
          allowPoliticalOrReligiousUsage: false,
          allowAntisocialOrHateUsage: false,
          creditNotation: 'unnecessary',
          allowRedistribution: true,
          modification: 'allowModificationRedistribution',
        },
        humanoid: { humanBones: Object.fromEntries(Object.keys(BONES).map((bone) => [bone, { node: index(bones[bone]) }])) },
        firstPerson: { meshAnnotations: meshNodes.map((node) => ({ node: index(node), type: 'auto' })) },
        lookAt: {
          offsetFromHeadBone: headToEyes,
          type: lookAtType,
          rangeMapHorizontalInner: rangeMaps.horizontalInner,
          rangeMapHorizontalOuter: rangeMaps.horizontalOuter,
          rangeMapVerticalDown: rangeMaps.verticalDown,
          rangeMapVerticalUp: rangeMaps.verticalUp,
        },
        expressions: { preset: Object.fromEntries([...expressionNames, ...lookExpressions].map((name) => [name, expression(name)])) },
      };
    };
  }
  const io = new NodeIO().registerExtensions([VrmcVrm, Vrm0]);
  return io.writeBinary(doc);
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const out = process.argv[2] ?? join(here, 'sample.vrm');
  const bytes = await buildSampleAvatar();
  await writeFile(out, bytes);
  console.log(`${out}: ${bytes.length} bytes`);
}
