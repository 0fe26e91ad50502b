// gazecast-client: what a JavaScript application needs to put gazecast on its avatars.
export { connectBridge } from './bridge_client.js';
export { CompactDecoder, ENUMS } from './compact.js';
export { FramePlayer } from './frame_player.js';
export { VrmGaze } from './vrm_gaze.js';
export { EyeContact } from './eye_contact.js';
