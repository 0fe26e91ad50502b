// The viewer in a headset (R36, R40): "Enter VR" starts an immersive-vr WebXR session that
// renders the world around the person, who joins it as a tracked character: each tick the
// headset's pose (the eyes' midpoint and the face's orientation) goes through the bridge,
// and characters looking at the person have their eyes re-aimed at the headset as it is now
// (gazecast-client's EyeContact).
//
// URL options: ?vr_character=ID (default "viewer"), ?vr_at=X,Z,HEADING_DEG (where the person
// stands in the world when the session starts; default 0,-2,0, facing +Z), ?xr=emulate (a
// Meta Quest 3 emulated by the iwer package, for machines without a headset: the tests).

import * as THREE from 'three';
import { EyeContact } from 'gazecast-client';

// The face looks along +Z (gazecast's conventions), a WebXR viewer along -Z.
const FACE_FROM_VIEWER = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), Math.PI);

export async function setupVr({ renderer, scene, state, bridge, button }) {
  const params = new URLSearchParams(location.search);
  const vr = {
    character: params.get('vr_character') || 'viewer',
    presenting: false,
    xrFrames: 0, // frames rendered in the session
    posesSent: 0,
    head: null, // the headset's eye midpoint in the world, [x, y, z]
    orientation: null, // the face's orientation in the world, [x, y, z, w]
    lastSentTick: -1,
    error: null,
  };
  state.vr = vr;
  const [x, z, heading] = (params.get('vr_at') ?? '0,-2,0').split(',').map(Number);
  // The person's room, placed in the world: its floor origin where they stand, turned so that
  // looking ahead (WebXR's -Z) faces the heading.
  const dolly = new THREE.Group();
  dolly.position.set(x || 0, 0, z || 0);
  dolly.rotation.y = ((heading || 0) * Math.PI) / 180 + Math.PI;
  const camera = new THREE.PerspectiveCamera(70, 1, 0.05, 400);
  dolly.add(camera);
  scene.add(dolly);
  vr.camera = camera;

  if (params.get('xr') === 'emulate') {
    const { XRDevice, metaQuest3 } = await import('/vendor/iwer.module.js');
    const device = new XRDevice(metaQuest3);
    device.installRuntime({ forceInstall: true });
    state.xrDevice = device; // tests move the emulated headset through it
  }
  const supported = Boolean(navigator.xr) && (await navigator.xr.isSessionSupported('immersive-vr'));
  button.disabled = !supported;
  button.title = supported ? '' : 'no WebXR headset (try ?xr=emulate)';

  const contact = new EyeContact({ viewer: vr.character });
  renderer.xr.setReferenceSpaceType('local-floor');

  button.addEventListener('click', async () => {
    try {
      // R36: the person joins the world as a tracked character (head only: WebXR has no eyes).
      const joined = await bridge.join({
        character: vr.character,
        tracking: { head: true, eyes: false },
        position: [x || 0, 0, z || 0],
        heading_deg: heading || 0,
      });
      if (!joined.ok) throw new Error(joined.error);
      const session = await navigator.xr.requestSession('immersive-vr', { optionalFeatures: ['local-floor'] });
      renderer.xr.enabled = true;
      await renderer.xr.setSession(session);
      vr.presenting = true;
      session.addEventListener('end', () => {
        vr.presenting = false;
        renderer.xr.enabled = false;
      });
    } catch (error) {
      vr.error = error.message;
      console.error('vr:', error);
    }
  });

  const position = new THREE.Vector3(), quaternion = new THREE.Quaternion(), size = new THREE.Vector3();
  const viewer = new THREE.Matrix4();
  return {
    get presenting() {
      return vr.presenting && renderer.xr.isPresenting;
    },
    // Renders the session's frame, then sends the headset's pose once per server tick (the
    // bridge coalesces too).
    render() {
      renderer.render(scene, camera);
      vr.xrFrames += 1;
      // The viewer pose (the eyes' midpoint; three's XR camera is not there: it encloses both
      // eyes' views), from the room into the world.
      const pose = renderer.xr.getFrame()?.getViewerPose(renderer.xr.getReferenceSpace());
      if (!pose) return;
      const { position: p, orientation: o } = pose.transform;
      viewer.compose(position.set(p.x, p.y, p.z), quaternion.set(o.x, o.y, o.z, o.w), size.set(1, 1, 1));
      viewer.premultiply(dolly.matrixWorld).decompose(position, quaternion, size);
      quaternion.multiply(FACE_FROM_VIEWER);
      vr.head = [position.x, position.y, position.z];
      vr.orientation = [quaternion.x, quaternion.y, quaternion.z, quaternion.w];
      if (state.ticks !== vr.lastSentTick) {
        vr.lastSentTick = state.ticks;
        bridge.sendPose(vr.character, {
          t_s: performance.now() / 1000,
          head_position_m: vr.head,
          head_orientation: vr.orientation,
        });
        vr.posesSent += 1;
      }
    },
    // R40: the frame to draw for `id` (its body `body`), eyes on the person where it looks at
    // them.
    eyeContact(frame, body) {
      if (!this.presenting || !frame || !body) return frame;
      const p = body.pose.position_m;
      const eyes = [p.x, p.y + (body.pose.eye_height_m ?? 1.65), p.z];
      return contact.apply(frame, { eyes, headingDeg: body.pose.heading_deg ?? 0 }, vr.head);
    },
    // The person's own figure is not drawn around their eyes.
    hides(id) {
      return this.presenting && id === vr.character;
    },
  };
}
