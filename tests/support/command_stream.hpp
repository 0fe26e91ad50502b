#pragma once
// A stream of commands among a few characters and objects (requests at objects, locations
// and other characters, immediate ones with priorities), with ticks in between, ending
// the world (as DeleteWorld and shutdown do) wherever the stream stops; and R15's check of
// what came out. The choices come from a source: an Rng for the property test
// (terminal_events_test), the fuzzer's bytes for the sequence fuzzer (tests/fuzz).

#include "commands.hpp"
#include "world_fixture.hpp"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace gazecast::testing {

struct CommandStream {
  std::vector<Event> events;
  std::set<std::string> monitors;  // request ids of monitors (ours and the controllers')
  int duplicates_refused = 0;      // submissions answered REJECTED DUPLICATE_ID
  std::uint64_t state_hash = 0;    // World::stateHash just before the world ended
};

/// How a stream is made: its objects and characters, the most ticks between two commands.
struct StreamShape {
  std::size_t objects = 6;
  std::size_t characters = 3;
  std::size_t max_ticks_between = 40;
};

/// Plays the commands `choices` picks; `choices.more()` says when the stream stops. A
/// Choices has uniform(), uniform(lo, hi), index(n), bernoulli(p) and more().
template <typename Choices>
CommandStream playCommandStream(Choices& choices, std::uint64_t seed, StreamShape shape = {}) {
  World world(WorldDef{seed, 60.0});
  CommandStream run;
  const auto keep = [&run](const StepResult& r) {
    run.events.insert(run.events.end(), r.events.begin(), r.events.end());
  };
  std::vector<std::string> objects, characters;
  for (std::size_t i = 0; i < shape.objects; ++i) {
    ObjectState o = sphereAt(numbered("o", i), {choices.uniform(-6, 6), choices.uniform(0.5, 2.5),
                                                choices.uniform(1, 12)});
    if (choices.bernoulli(0.3))
      o.velocity_m_s = {choices.uniform(-2, 2), 0, choices.uniform(-3, 0)};
    if (choices.bernoulli(0.4)) o.tags = {{"ball", 1.0}};
    (void)putObject(world, o);
    objects.push_back(o.id);
  }
  for (std::size_t i = 0; i < shape.characters; ++i) {
    CharacterDef def;
    def.id = numbered("c", i);
    def.body.position_m = {choices.uniform(-2, 2), 0, 0};
    def.controllers = defaultControllers();
    def.controllers->push_back({ControllerKind::kTag, "ball", {{"p_monitor_peripheral", 1}}});
    (void)addCharacter(world, def);
    characters.push_back(def.id);
  }
  // R33 Action templates: two actions: one timed with a monitor and a duration, one client-driven
  // that keeps the head still; started, advanced and stopped among the rest.
  const std::vector<std::string> actions = {"grab", "peek"};
  {
    ActionRequest look;
    look.target = "it";
    look.glance = Glance::kGaze;
    ActionRequest watch = look;
    watch.kind = ActionRequest::Kind::kMonitor;
    watch.interval_s = 0.5;
    ActionRequest purge;
    purge.kind = ActionRequest::Kind::kPurge;
    ActionTemplate grab{"grab", {"it"}, {}, std::nullopt};
    grab.periods = {{"reach", 0.0, false, {look, watch}},
                    {"hold", std::nullopt, true, {look}},
                    {"let-go", std::nullopt, false, {purge}}};
    ActionTemplate peek{"peek", {"it"}, {}, 1.5};
    peek.periods = {{"glance", 0.0, false, {watch}}, {"stare", 0.7, true, {look}}};
    (void)world.apply(cmd::DefineAction{grab});
    (void)world.apply(cmd::DefineAction{peek});
  }
  // Every id submitted, by kind: for duplicates (an id is reused by its own kind only) and
  // purges.
  std::vector<std::string> ids, immediate_ids, monitor_ids;
  while (choices.more()) {
    const std::string& character = characters[choices.index(characters.size())];
    const std::string& object = objects[choices.index(objects.size())];
    const double pick = choices.uniform();
    if (pick < 0.5) {
      const bool monitor = pick >= 0.25;
      std::vector<std::string>& same_kind = monitor ? monitor_ids : immediate_ids;
      const std::string id = !same_kind.empty() && choices.bernoulli(0.15)
                                 ? same_kind[choices.index(same_kind.size())]  // may be live
                                 : numbered(monitor ? "m" : "i", ids.size());
      same_kind.push_back(id);
      const double aim = choices.uniform();
      Request r = aim < 0.7    ? objectRequest(id, object)
                  : aim < 0.85 ? locationRequest(id, {choices.uniform(-5, 5), 1.5, 8})
                               : objectRequest(id, object);
      if (aim >= 0.85) {  // R26: another character (or itself, which is refused)
        r.target = Target::character(characters[choices.index(characters.size())],
                                     static_cast<CharacterPart>(choices.index(3)));
      }
      r.requester = choices.bernoulli(0.5) ? "nav" : "look";
      if (!monitor && choices.bernoulli(0.3)) {
        r.priority = static_cast<int>(choices.index(4)) - 1;  // R31: -1..2, preemption
      }
      if (monitor && choices.bernoulli(0.5)) r.max_times = 1 + static_cast<int>(choices.index(3));
      if (monitor) r.interval_s = choices.uniform(0, 2);
      const CommandResult c =
          monitor ? submitMonitor(world, character, r) : submitImmediate(world, character, r);
      if (c.status.ok()) {
        const auto& outcome = std::get<SubmitOutcome>(c.value);
        if (outcome.kind == EventKind::kRejected && outcome.reason == Reason::kDuplicateId) {
          ++run.duplicates_refused;
        } else if (monitor) {
          run.monitors.insert(id);
        }
      }
      ids.push_back(id);
    } else if (pick < 0.6 && !ids.empty()) {
      const double how = choices.uniform();
      PurgeFilter filter = how < 0.4   ? byRequest(ids[choices.index(ids.size())], "look")
                           : how < 0.7 ? byRequester(choices.bernoulli(0.5) ? "nav" : "look")
                                       : byTarget(Target::object(object));
      (void)purge(world, character, filter);
    } else if (pick < 0.65) {
      (void)removeObject(world, object);
    } else if (pick < 0.68 && characters.size() > 1) {
      (void)world.apply(cmd::RemoveCharacter{character});
      std::erase(characters, character);
    } else if (pick < 0.8) {
      const std::string& action = actions[choices.index(actions.size())];
      const double what = choices.uniform();
      if (what < 0.5) {
        const Target it = choices.bernoulli(0.7)
                              ? Target::object(object)
                              : Target::character(characters[choices.index(characters.size())]);
        (void)world.apply(cmd::StartAction{character, action, "act", {{"it", it}}});
      } else if (what < 0.8) {
        (void)world.apply(cmd::AdvanceAction{character, action});
      } else {
        (void)world.apply(cmd::StopAction{character, action});
      }
    } else if (pick < 0.86) {
      // R29 Conversation gaze: conversations start (members may be taken or gone: refused), change
      // speaker and end, their requests keeping R15 like the rest.
      const std::string conversation = numbered("k", choices.index(3));
      const double what = choices.uniform();
      if (what < 0.5) {
        std::vector<std::string> members = {character,
                                            characters[choices.index(characters.size())]};
        (void)world.apply(
            cmd::StartConversation{conversation, members, choices.bernoulli(0.8) ? character : ""});
      } else if (what < 0.8) {
        (void)world.apply(cmd::SetSpeaker{conversation, character});
      } else {
        (void)world.apply(cmd::EndConversation{conversation});
      }
    }
    if (choices.bernoulli(0.5)) {
      const std::size_t ticks = choices.index(shape.max_ticks_between);
      for (std::size_t t = 0; t < ticks; ++t) keep(world.step());
    }
  }
  run.state_hash = world.stateHash();
  keep(world.end(choices.bernoulli(0.5) ? Reason::kWorldDeleted : Reason::kShutdown));
  return run;
}

/// What R15 says of a stream's events, counted; `violation` is the first break of it.
struct TerminalEventsCheck {
  std::optional<std::string> violation;
  int requests = 0;          // submissions seen, each ending with one terminal event
  int duplicate_events = 0;  // REJECTED DUPLICATE_ID of refused twins
  int cut_short = 0;         // CANCELLED by a removal or the world's end
  int actions = 0;           // R33 Action templates: actions started, each ending once
};

/// Every request's events arrive in tick order and end with exactly one terminal event,
/// nothing after it; a refused twin's REJECTED is flagged duplicate and counted apart.
inline TerminalEventsCheck checkTerminalEvents(const CommandStream& run) {
  TerminalEventsCheck check;
  const auto fail = [&check](std::string why) {
    if (!check.violation) check.violation = std::move(why);
  };
  // (character, request id) -> its events, in the order they came.
  std::map<std::pair<std::string, std::string>, std::vector<const Event*>> by_request;
  // R33 Action templates: (character, action) -> its own events; a name may start again once it
  // ended.
  std::map<std::pair<std::string, std::string>, bool> action_open;
  std::int64_t last_tick = 0;
  for (const Event& e : run.events) {
    if (e.tick < last_tick) fail("events out of tick order at tick " + std::to_string(e.tick));
    last_tick = e.tick;
    if (!e.action.empty()) {
      bool& open = action_open[{e.character, e.action}];
      const bool terminal =
          e.kind == EventKind::kActionEnded || e.kind == EventKind::kActionCancelled;
      if (e.kind == EventKind::kActionStarted) {
        if (open) fail(e.character + " " + e.action + ": started twice");
        open = true;
        ++check.actions;
      } else if (!open) {
        fail(e.character + " " + e.action + ": " + std::string(toString(e.kind)) +
             " outside the action");
      } else if (terminal) {
        open = false;
      }
      continue;
    }
    if (e.reason == Reason::kUnknownRequest) continue;  // a Purge's answer, not a request
    if (e.duplicate != (e.reason == Reason::kDuplicateId)) fail("duplicate flag on " + e.request);
    if (e.duplicate) {  // the refused twin's own terminal event
      ++check.duplicate_events;
      continue;
    }
    by_request[{e.character, e.request}].push_back(&e);
  }
  if (check.duplicate_events != run.duplicates_refused) fail("duplicate refusals miscounted");
  for (const auto& [key, events] : by_request) {
    const Event& first = *events.front();
    const bool monitor = run.monitors.contains(first.request) ||
                         first.request.find(":monitor:") != std::string::npos;
    // Ids are reused only after a request has ended: split into submissions at each
    // terminal event; each must end with one.
    bool open = false;
    for (const Event* e : events) {
      if (!open) ++check.requests;
      open = !terminalKind(e->kind, monitor);
      check.cut_short += e->kind == EventKind::kCancelled;
    }
    if (open) fail(key.first + " " + key.second + ": no terminal event");
  }
  for (const auto& [key, open] : action_open) {
    if (open) fail(key.first + " action " + key.second + ": no terminal event");
  }
  return check;
}

}  // namespace gazecast::testing
