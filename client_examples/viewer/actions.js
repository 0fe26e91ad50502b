// The viewer's action controls (R33): the menu's choice of a defined action and of the
// targets it binds, and the panel's line of the selected character's actions under way.
// The service has no call that lists a template's targets, so the user names the one the
// clicked object fills.

/// "cup companion=bo" -> { target_name: 'cup', bindings: { companion: 'bo' } }: the first
/// bare word names the target the clicked object fills, NAME=ID words bind the others.
export function parseTargets(text) {
  const bindings = {};
  let target_name = '';
  for (const word of (text ?? '').trim().split(/\s+/).filter(Boolean)) {
    const at = word.indexOf('=');
    if (at > 0) bindings[word.slice(0, at)] = word.slice(at + 1);
    else if (!target_name) target_name = word;
  }
  return { target_name, bindings };
}

/// A character's actions under way (GetWorld's ActionState), in starting order.
export const actionsOf = (state, character) => state.actions.filter((a) => a.character_id === character);

/// The selected character's newest action under way, or undefined.
export const actionUnderWay = (state) => actionsOf(state, state.selected).at(-1)?.action_id;

/// "drink · sip" for each action under way, '–' for none.
export const describeActions = (actions) =>
  actions.length ? actions.map((a) => `${a.action_id} · ${a.period || 'starting'}`).join(', ') : '–';

/// Fills the menu's #act-action from the world's action names (keeping the choice) and the
/// panel's #action from the selected character's actions under way.
export function renderActions(state) {
  const $ = (id) => document.getElementById(id);
  const select = $('act-action');
  const names = state.actionNames;
  if (select.options.length !== names.length || names.some((n, i) => select.options[i].value !== n)) {
    const chosen = select.value;
    select.replaceChildren(...names.map((n) => new Option(n, n)));
    if (names.includes(chosen)) select.value = chosen;
    $('act-target').value = state.actTargets[select.value] ?? '';
  }
  $('act-start').disabled = names.length === 0;
  $('action').textContent = describeActions(actionsOf(state, state.selected));
}
