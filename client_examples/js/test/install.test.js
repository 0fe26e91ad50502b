// gazecast-client installed as an application installs it, into a scratch folder: from the
// folder (`npm install ./client_examples/js`, as the README says) and from its packed
// tarball (what `files` ships), then imported by name from a script there, which plays two
// frames back with its FramePlayer. npm needs no network for either: the package has no
// dependencies (three and three-vrm are optional peers).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const packageDir = fileURLToPath(new URL('..', import.meta.url));
const npm = (args, cwd) =>
  execFileSync('npm', [...args, '--offline', '--no-audit', '--no-fund', '--loglevel=error'], { cwd, encoding: 'utf8' });

// What the script in the scratch folder prints: the exports it found and a played frame.
const SCRIPT = `
import { CompactDecoder, FramePlayer, VrmGaze, connectBridge } from 'gazecast-client';
import { FramePlayer as Same } from 'gazecast-client/frame_player.js';
const frame = (yaw) => ({ character_id: 'ann', left_eye: { yaw_deg: yaw, pitch_deg: 0 }, right_eye: { yaw_deg: yaw, pitch_deg: 0 },
  head: { yaw_deg: 0, pitch_deg: 0 }, shoulder_yaw_deg: 0, gaze_dir: { x: 0, y: 0, z: 1 }, fixation_m: { x: 0, y: 1.6, z: 2 },
  left_lid_closure: 0, right_lid_closure: 0, phase: 'PHASE_FIXATING' });
const player = new FramePlayer({ delayS: 0.1 });
player.push(frame(0), 0, 0.05);
player.push(frame(10), 0.1, 0.15);
const mid = player.sample('ann', 0.2); // renders 0.05 s: half way
console.log(JSON.stringify({
  types: [typeof CompactDecoder, typeof FramePlayer, typeof VrmGaze?.apply, typeof connectBridge],
  same: Same === FramePlayer, renderS: player.renderTimeS(), yaw: mid.left_eye.yaw_deg, phase: mid.phase,
}));
`;

function installAndRun(what) {
  const scratch = mkdtempSync(join(tmpdir(), 'gazecast-client-install-'));
  try {
    writeFileSync(join(scratch, 'package.json'), JSON.stringify({ name: 'scratch', private: true, type: 'module' }));
    const from = what === 'tarball' ? join(scratch, npm(['pack', packageDir, '--pack-destination', scratch], scratch).trim().split('\n').at(-1)) : packageDir;
    npm(['install', from], scratch);
    writeFileSync(join(scratch, 'use.js'), SCRIPT);
    return JSON.parse(execFileSync(process.execPath, ['use.js'], { cwd: scratch, encoding: 'utf8' }));
  } finally {
    rmSync(scratch, { recursive: true, force: true });
  }
}

for (const what of ['folder', 'tarball']) {
  test(`npm install of the ${what} gives gazecast-client, importable by name`, { timeout: 120000 }, () => {
    const got = installAndRun(what);
    assert.deepEqual(got.types, ['function', 'function', 'function', 'function']);
    assert.equal(got.same, true, 'the subpath export is the same module');
    assert.ok(Math.abs(got.renderS - 0.05) < 1e-9, `render time ${got.renderS}`);
    assert.ok(Math.abs(got.yaw - 5) < 1e-9, `yaw ${got.yaw}`);
    assert.equal(got.phase, 'PHASE_FIXATING');
  });
}
