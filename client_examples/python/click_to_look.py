#!/usr/bin/python3
"""click_to_look: the paper's user menu, in a terminal.

Lists the objects of a world and lets you make a character glance at, gaze at, monitor or
purge one of them, and shows what happens: the reply at once (accepted, lock busy, rejected
and why), then the request's events as the character carries it out.

  click_to_look.py --server 127.0.0.1:50051 --world columns --token demo [--character walker]

Commands (an object is its number in the list or its id):
  list                 the objects, numbered, with their distance from the character
  glance OBJ [PRIO]    an Immediate request: a short look now (PRIO: its priority, R31:
                       a higher one takes the look from a lower one; default 0)
  gaze OBJ [PRIO]      an Immediate request: a long look now
  monitor OBJ [SEC]    a Monitor request: look at it every SEC seconds (default 2)
  purge OBJ            remove every request of this character aimed at OBJ
  traits NAME=V ...    R32: set traits (curiosity, shyness, alertness, sociability; 0..1)
  talk ID ...          R29: a conversation of this character (speaking) and the others
  speaker ID           R29: a turn change ('-': nobody speaks)
  hush                 R29: end the conversation
  define FILE.json     R33: define the action templates of a file (one, a list, or a
                       scene's "actions")
  act ACTION T=ID ...  R33: start a defined action on this character, each target T bound
                       to ID (a character of the world, else an object: id or number)
  advance ACTION       R33: start its next period now
  stop ACTION          R33: cancel it
  now                  where the character looks at this moment
  character ID         select another character
  wait SEC             pause (for scripted use)
  help, quit
"""
import argparse
import json
import math
import sys
import threading
import time

import grpc

from google.protobuf import json_format

from gazecast import Client, describe_error, short_name
from gazecast.v1 import service_pb2 as pb, types_pb2 as types


# R29: the menu's one conversation.
CONVERSATION = "menu-chat"

# R33: the keys of an action template file (the scene format), by level and request kind.
TEMPLATE_KEYS = {"name", "targets", "periods", "duration_s"}
PERIOD_KEYS = {"name", "at_s", "keep_head_still", "requests"}
REQUEST_KEYS = {
    "immediate": {"target", "glance", "keep_head_still", "min_distance_m", "priority", "length_s"},
    "monitor": {"target", "glance", "keep_head_still", "interval_s", "max_times",
                "min_distance_m", "length_s"},
    "purge": {"target"},
}


def check_keys(where, value, allowed):
    if not isinstance(value, dict):
        raise ValueError(f"{where or '/'}: not an object")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise ValueError(f"{where or '/'}: unknown key '{unknown[0]}'")


def action_template(t, where):
    """An ActionTemplate from the scene format's snake_case JSON (R33); `where` is its JSON
    pointer, for the errors."""
    check_keys(where, t, TEMPLATE_KEYS)
    message = {k: t[k] for k in ("name", "targets", "duration_s") if k in t}
    message["periods"] = []
    for i, period in enumerate(t.get("periods", [])):
        at = f"{where}/periods/{i}"
        check_keys(at, period, PERIOD_KEYS)
        p = {k: period[k] for k in ("name", "at_s", "keep_head_still") if k in period}
        p["requests"] = []
        for j, request in enumerate(period.get("requests", [])):
            if not isinstance(request, dict) or len(request) != 1 or \
                    next(iter(request)) not in REQUEST_KEYS:
                raise ValueError(f"{at}/requests/{j}: not one of "
                                 "{\"immediate\" | \"monitor\" | \"purge\": {...}}")
            kind, body = next(iter(request.items()))
            check_keys(f"{at}/requests/{j}/{kind}", body, REQUEST_KEYS[kind])
            r = dict(body, kind="ACTION_REQUEST_KIND_" + kind.upper())
            if "glance" in r:  # "gaze", "glance" or "dont_care", any case
                r["glance"] = "GLANCE_" + str(r["glance"]).upper()
            p["requests"].append(r)
        message["periods"].append(p)
    try:
        return json_format.ParseDict(message, types.ActionTemplate())
    except json_format.ParseError as error:
        raise ValueError(f"{where or '/'}: {error}")


class Menu:
    def __init__(self, client, world, character, requester):
        self.client = client
        self.world = world
        self.requester = requester
        self.count = 0
        self.latest = None  # the newest CharacterFrame of the selected character
        self.lock = threading.Lock()
        self.stream = None
        self.watched = []  # the requesters of the stream
        self.actions = set()  # R33: actions whose requests' events to show
        self.select(character)

    # ---- the world -----------------------------------------------------------------------
    def state(self):
        return self.client.call("GetWorld", pb.GetWorldRequest(world_id=self.world,
                                                               include_state=True))

    def objects(self):
        return list(self.state().objects)

    def resolve(self, name):
        """An object id from a list number or an id; None (and a message) if neither."""
        objects = self.objects()
        if name.isdigit() and 1 <= int(name) <= len(objects):
            return objects[int(name) - 1].id
        if any(o.id == name for o in objects):
            return name
        print(f"no object '{name}' (try: list)")
        return None

    # ---- the selected character's stream -------------------------------------------------
    def select(self, character):
        world = self.state()
        ids = list(world.character_ids)
        if not ids:
            raise SystemExit(f"world '{self.world}' has no characters")
        if character and character not in ids:
            raise SystemExit(f"no character '{character}' in world '{self.world}' "
                             f"(it has {', '.join(ids)})")
        self.character = character or ids[0]
        self.actions.update(world.action_names)
        self.watch()
        print(f"character: {self.character} in world {self.world}")

    def watch(self):
        """(Re)starts the stream, and waits for its first message: events from then on
        are never lost, so a call made after it is heard of."""
        if self.stream is not None:
            self.stream.cancel()
        # R33: an action's own events go to the menu's requester, its looks' to action:NAME.
        self.watched = [self.requester, "conversation:" + CONVERSATION,
                        *("action:" + name for name in sorted(self.actions))]
        self.stream = self.client.watch(pb.WatchRequest(
            world_id=self.world, character_ids=[self.character], requesters=self.watched,
            rate_hz=10.0))
        ready = threading.Event()
        threading.Thread(target=self.follow, args=(self.stream, ready), daemon=True).start()
        ready.wait(5.0)

    def follow(self, stream, ready):
        try:
            for message in stream:
                ready.set()
                for event in message.tick.events:
                    reason = (" " + short_name(types.Reason, event.reason, "REASON_")
                              if event.reason else "")
                    # R33: an action's own events have no request id: ACTION/PERIOD instead.
                    name = event.request_id or "/".join(filter(None, (event.action_id,
                                                                      event.period)))
                    print(f"  [{message.tick.t_s:7.2f}s] {name}: "
                          f"{short_name(types.EventKind, event.event, 'EVENT_KIND_')}{reason}",
                          flush=True)
                for frame in message.tick.frames:
                    with self.lock:
                        self.latest = frame
        except grpc.RpcError as error:
            if error.code() != grpc.StatusCode.CANCELLED:
                print(f"watch ended: {describe_error(error)}", flush=True)
        finally:
            ready.set()

    # ---- the menu ------------------------------------------------------------------------
    def list(self):
        world = self.state()
        me = next(c for c in world.characters if c.character_id == self.character)
        here = me.body.position_m
        aware = set(me.aware_of)
        for n, o in enumerate(world.objects, 1):
            p = o.position_m
            distance = math.dist((p.x, p.y, p.z), (here.x, here.y, here.z))
            print(f"{n:3d}  {o.id:<16} {distance:6.1f} m  interest {o.interest:.2f}"
                  f"{'  (aware)' if o.id in aware else ''}")

    def next_id(self, verb):
        self.count += 1
        return f"menu-{verb}-{self.count}"

    def outcome(self, what, reply):
        o = reply.outcome
        kind = short_name(pb.Outcome, o.outcome, "OUTCOME_")
        if o.outcome == pb.OUTCOME_LOCK_BUSY:
            detail = f": held by {o.holder_request_id} of {o.holder_requester}"
        elif o.outcome == pb.OUTCOME_REJECTED:
            detail = ": " + short_name(types.Reason, o.reason, "REASON_")
        else:
            detail = ""
        print(f"{what}: {kind}{detail} ({o.request_id}, tick {o.tick})")

    def look(self, glance, name, priority="0"):
        target = self.resolve(name)
        if target is None:
            return
        verb = "glance" if glance == types.GLANCE_GLANCE else "gaze"
        reply = self.client.call("Immediate", pb.ImmediateRequest(
            world_id=self.world, character_id=self.character, request_id=self.next_id(verb),
            requester=self.requester, target=types.Target(object_id=target), glance=glance,
            priority=int(priority)))
        self.outcome(f"{verb} {target}", reply)

    def monitor(self, name, interval="2"):
        target = self.resolve(name)
        if target is None:
            return
        reply = self.client.call("Monitor", pb.MonitorRequest(
            world_id=self.world, character_id=self.character,
            request_id=self.next_id("monitor"), requester=self.requester,
            target=types.Target(object_id=target), interval_s=float(interval)))
        self.outcome(f"monitor {target}", reply)

    def purge(self, name):
        target = self.resolve(name)
        if target is None:
            return
        reply = self.client.call("Purge", pb.PurgeRequest(
            world_id=self.world, character_id=self.character,
            target=types.Target(object_id=target), purger=self.requester))
        print(f"purge {target}: removed {reply.removed}")

    def traits(self, *assignments):
        traits = types.Traits()
        for assignment in assignments:
            name, _, value = assignment.partition("=")
            if name not in ("curiosity", "shyness", "alertness", "sociability") or not value:
                raise ValueError(f"'{assignment}' is not NAME=VALUE with a trait name")
            setattr(traits, name, float(value))
        reply = self.client.call("UpdateProfile", pb.UpdateProfileRequest(
            world_id=self.world, character_id=self.character, profile=types.Profile(traits=traits)))
        p = reply.profile
        given = ", ".join(f"{n} {getattr(p.traits, n):.2f}"
                          for n in ("curiosity", "shyness", "alertness", "sociability")
                          if p.traits.HasField(n))
        print(f"traits: {given}; p_look_around {p.p_look_around:.2f}, "
              f"perception_range_m {p.perception_range_m:.1f}")

    def talk(self, *others):
        reply = self.client.call("StartConversation", pb.StartConversationRequest(
            world_id=self.world, conversation_id=CONVERSATION,
            members=[self.character, *others], speaker=self.character))
        print(f"talk: {CONVERSATION} with {', '.join(others)}, {self.character} speaks "
              f"(tick {reply.applies_at_tick})")

    def speaker(self, who):
        speaker = "" if who == "-" else who
        reply = self.client.call("SetSpeaker", pb.SetSpeakerRequest(
            world_id=self.world, conversation_id=CONVERSATION, speaker=speaker))
        print(f"speaker: {speaker or 'nobody'} (tick {reply.applies_at_tick})")

    def hush(self):
        reply = self.client.call("EndConversation", pb.EndConversationRequest(
            world_id=self.world, conversation_id=CONVERSATION))
        print(f"hush: {CONVERSATION} ended (tick {reply.applies_at_tick})")

    def define(self, path):
        with open(path) as f:
            document = json.load(f)
        # One template, a list of them, or a scene file's "actions"; all checked first.
        if isinstance(document, dict) and "actions" in document:
            templates, where = document["actions"], "/actions"
        elif isinstance(document, list):
            templates, where = document, ""
        else:
            templates, where = [document], None
        if not isinstance(templates, list):
            raise ValueError(f"{path}: {where}: not a list")
        try:
            messages = [action_template(t, "" if where is None else f"{where}/{i}")
                        for i, t in enumerate(templates)]
        except ValueError as error:
            raise ValueError(f"{path}: {error}")
        for action in messages:
            reply = self.client.call("DefineAction", pb.DefineActionRequest(
                world_id=self.world, action=action))
            self.actions.add(action.name)
            print(f"define {action.name}: {'replaced' if reply.replaced else 'defined'}, "
                  f"targets {', '.join(action.targets) or 'none'}, "
                  f"periods {', '.join(p.name for p in action.periods)} "
                  f"(tick {reply.applies_at_tick})")

    def binding(self, assignment, characters):
        name, _, value = assignment.partition("=")
        if not name or not value:
            raise ValueError(f"'{assignment}' is not TARGET=ID")
        if value in characters:  # R26: the character's eyes
            return name, types.Target(character=types.CharacterTarget(character_id=value))
        if value.isdigit():  # a list number
            objects = self.objects()
            if 1 <= int(value) <= len(objects):
                value = objects[int(value) - 1].id
        return name, types.Target(object_id=value)

    def act(self, action, *assignments):
        world = self.state()
        bindings = dict(self.binding(a, set(world.character_ids)) for a in assignments)
        # Hear of its looks too (a defined name only: a bad one would end the stream).
        if action in world.action_names and "action:" + action not in self.watched:
            self.actions.add(action)
            self.watch()
        reply = self.client.call("StartAction", pb.StartActionRequest(
            world_id=self.world, character_id=self.character, action_id=action,
            requester=self.requester, bindings=bindings))
        bound = ", ".join(f"{n}={t.object_id or 'char ' + t.character.character_id}"
                          for n, t in bindings.items())
        print(f"act {action} on {self.character}: {bound or 'no targets'} "
              f"(tick {reply.applies_at_tick})")

    def advance(self, action):
        reply = self.client.call("AdvanceAction", pb.AdvanceActionRequest(
            world_id=self.world, character_id=self.character, action_id=action))
        print(f"advance {action}: next period (tick {reply.applies_at_tick})")

    def stop(self, action):
        reply = self.client.call("StopAction", pb.StopActionRequest(
            world_id=self.world, character_id=self.character, action_id=action))
        print(f"stop {action}: stopped (tick {reply.applies_at_tick})")

    def now(self):
        with self.lock:
            f = self.latest
        if f is None:
            print("no frame yet")
            return
        focus = f.focus.object_id or short_name(types.FocusKind, f.focus.kind, "FOCUS_KIND_")
        print(f"{self.character} looks at {focus}: "
              f"{short_name(types.Source, f.source, 'SOURCE_')}, "
              f"{short_name(types.LookClass, f.look, 'LOOK_CLASS_')}, "
              f"{short_name(types.Phase, f.phase, 'PHASE_')}; head yaw {f.head.yaw_deg:.1f} deg, "
              f"eyes yaw {(f.left_eye.yaw_deg + f.right_eye.yaw_deg) / 2:.1f} deg, "
              + (f"lids {max(f.left_lid_closure, f.right_lid_closure):.2f}" if f.has_lids
                 else "no lids"))

    def run_command(self, line):
        words = line.split()
        if not words:
            return True
        verb, args = words[0].lower(), words[1:]
        commands = {
            "list": (0, self.list),
            "glance": (1, lambda *a: self.look(types.GLANCE_GLANCE, *a)),
            "gaze": (1, lambda *a: self.look(types.GLANCE_GAZE, *a)),
            "monitor": (1, self.monitor),
            "purge": (1, self.purge),
            "now": (0, self.now),
            "traits": (1, self.traits),
            "talk": (1, self.talk),
            "speaker": (1, self.speaker),
            "hush": (0, self.hush),
            "define": (1, self.define),
            "act": (1, self.act),
            "advance": (1, self.advance),
            "stop": (1, self.stop),
            "character": (1, self.select),
            "wait": (1, lambda seconds: time.sleep(float(seconds))),
        }
        if verb in ("quit", "exit"):
            return False
        if verb == "help" or verb not in commands:
            print("Commands" + __doc__.split("Commands", 1)[1].rstrip())
            return True
        needed, command = commands[verb]
        if len(args) < needed:
            print(f"{verb} needs {needed} argument{'s' if needed > 1 else ''} (try: help)")
            return True
        try:
            command(*args)
        except grpc.RpcError as error:
            print(f"{verb}: {describe_error(error)}")
        except (ValueError, OSError) as error:
            print(f"{verb}: {error}")
        return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    parser.add_argument("--server", default="127.0.0.1:50051")
    parser.add_argument("--world", default="columns")
    parser.add_argument("--token", required=True, help="the world's access token")
    parser.add_argument("--character", default="", help="default: the world's first")
    parser.add_argument("--requester", default="menu", help="who the requests come from")
    args = parser.parse_args()
    try:
        menu = Menu(Client(args.server, args.token, args.world), args.world, args.character, args.requester)
        menu.list()
    except grpc.RpcError as error:
        raise SystemExit(f"click_to_look: {describe_error(error)}")
    prompt = "> " if sys.stdin.isatty() else ""
    while True:
        try:
            line = input(prompt)
        except EOFError:
            break
        if not menu.run_command(line):
            break
    menu.stream.cancel()


if __name__ == "__main__":
    main()
