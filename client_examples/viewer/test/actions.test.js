// The viewer's action controls (R33) without a server or a browser: what the menu's
// #act-target text binds, and what the panel says of the actions under way.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { actionUnderWay, describeActions, parseTargets } from '../actions.js';

test('the first bare word names the target the clicked object fills, NAME=ID the others', () => {
  assert.deepEqual(parseTargets('cup companion=bo'), { target_name: 'cup', bindings: { companion: 'bo' } });
  assert.deepEqual(parseTargets(' companion=bo  cup extra '), { target_name: 'cup', bindings: { companion: 'bo' } });
  assert.deepEqual(parseTargets(''), { target_name: '', bindings: {} });
});

test('the panel shows the selected character\'s actions and periods; stop takes the newest', () => {
  const state = {
    selected: 'ann',
    actions: [
      { character_id: 'ann', action_id: 'drink', period: 'sip' },
      { character_id: 'bo', action_id: 'wave', period: '' },
      { character_id: 'ann', action_id: 'nod', period: '' },
    ],
  };
  assert.equal(describeActions(state.actions.filter((a) => a.character_id === 'ann')), 'drink · sip, nod · starting');
  assert.equal(describeActions([]), '–');
  assert.equal(actionUnderWay(state), 'nod');
  assert.equal(actionUnderWay({ ...state, selected: 'cy' }), undefined);
});
