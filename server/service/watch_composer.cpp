#include "watch_composer.hpp"

#include <algorithm>
#include <cmath>

namespace gazecast::service {
namespace {

grpc::Status invalid(const std::string& what) { return {grpc::StatusCode::INVALID_ARGUMENT, what}; }

// Watch and UpdateWatch share these two fields: an area and a budget.
std::variant<std::optional<AreaOfInterest>, grpc::Status> areaField(bool has_area,
                                                                    const pb::AreaOfInterest& in) {
  if (!has_area) return std::optional<AreaOfInterest>{};
  auto checked = areaOf(in, "area");
  if (auto* status = std::get_if<grpc::Status>(&checked)) return *status;
  return std::optional<AreaOfInterest>(std::get<AreaOfInterest>(std::move(checked)));
}

}  // namespace

std::variant<WatchSettings, grpc::Status> WatchSettings::parse(const pb::WatchRequest& request) {
  if (!(request.rate_hz() >= 0.0 && request.rate_hz() <= 1000.0)) {
    return invalid("rate_hz must be in [0, 1000]");
  }
  if (!pb::FrameEncoding_IsValid(request.encoding())) {
    return invalid("encoding " + std::to_string(request.encoding()) +
                   " is not a FrameEncoding (FULL, COMPACT)");
  }
  auto area = areaField(request.has_area(), request.area());
  if (auto* status = std::get_if<grpc::Status>(&area)) return *status;
  if (grpc::Status budget = checkBudget(request.max_bytes_per_s(), "max_bytes_per_s");
      !budget.ok()) {
    return budget;
  }
  WatchSettings settings;
  settings.characters = {request.character_ids().begin(), request.character_ids().end()};
  settings.compact = request.encoding() == pb::FRAME_ENCODING_COMPACT;
  settings.omit_awareness = request.omit_awareness();
  settings.requesters = {request.requesters().begin(), request.requesters().end()};
  settings.rate_hz = request.rate_hz();
  settings.area = std::get<std::optional<AreaOfInterest>>(std::move(area));
  settings.max_bytes_per_s = request.max_bytes_per_s();
  return settings;
}

std::variant<WatchSettings::Change, grpc::Status> WatchSettings::parse(
    const pb::UpdateWatchRequest& request) {
  auto area = areaField(request.has_area(), request.area());
  if (auto* status = std::get_if<grpc::Status>(&area)) return *status;
  Change change;
  change.area = std::get<std::optional<AreaOfInterest>>(std::move(area));
  if (request.has_max_bytes_per_s()) {
    if (grpc::Status budget = checkBudget(request.max_bytes_per_s(), "max_bytes_per_s");
        !budget.ok()) {
      return budget;
    }
    change.max_bytes_per_s = request.max_bytes_per_s();
  }
  return change;
}

void WatchSettings::apply(const Change& change) {
  area = change.area;
  if (change.max_bytes_per_s) max_bytes_per_s = *change.max_bytes_per_s;
}

bool WatchSettings::awaits(const TickData& tick) const {
  return std::any_of(tick.events.begin(), tick.events.end(),
                     [&](const pb::RequestEvent& e) { return requesters.contains(e.requester()); });
}

std::int64_t WatchSettings::ticksPerMessage(double tick_hz) const {
  if (rate_hz <= 0.0) return 1;
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(tick_hz / rate_hz - 1e-9)));
}

WatchComposer::WatchComposer(WatchSettings settings, double tick_hz)
    : settings_(std::move(settings)),
      ticks_per_message_(settings_.ticksPerMessage(tick_hz)),
      selector_(ticks_per_message_, tick_hz) {
  selector_.setArea(settings_.area);
  selector_.setBudget(settings_.max_bytes_per_s);
}

void WatchComposer::update(const WatchSettings::Change& change) {
  settings_.apply(change);
  selector_.setArea(settings_.area);
  selector_.setBudget(settings_.max_bytes_per_s);
}

std::size_t WatchComposer::hear(const TickData& tick) {
  // One tick's own output never counts as backlog, so a watcher that keeps up is never
  // ended, however much a tick brings (R27: a crowd's first tick makes every character
  // aware of every other).
  const std::size_t behind = batch_.count;
  for (std::size_t i = 0; i < tick.events.size(); ++i) {
    if (!settings_.requesters.contains(tick.events[i].requester())) continue;
    tick.events_wire.appendTo(batch_.events, i);
    ++batch_.count;
  }
  const bool everyone = settings_.characters.empty() && !selector_.hasArea();
  if (settings_.omit_awareness) {
    // frames and events only
  } else if (settings_.compact) {
    queueAwareness(tick);
  } else if (everyone) {
    // Every character's: the tick's bytes as they are.
    batch_.awareness += tick.awareness_wire.wire;
    batch_.count += tick.awareness.size();
  } else {
    for (const std::uint32_t i : awarenessOf(tick)) {
      tick.awareness_wire.appendTo(batch_.awareness, i);
      ++batch_.count;
    }
  }
  if (everyone) {
    batch_.contacts += tick.contacts_wire.wire;
    batch_.count += tick.contacts.size();
  } else {
    for (std::size_t i = 0; i < tick.contacts.size(); ++i) {
      const pb::ContactChange& c = tick.contacts[i];
      if (!settings_.watches(c.a()) && !settings_.watches(c.b())) continue;
      if (selector_.hasArea() && !inArea(tick, c.a()) && !inArea(tick, c.b())) continue;
      tick.contacts_wire.appendTo(batch_.contacts, i);
      ++batch_.count;
    }
  }
  return behind;
}

bool WatchComposer::due(const TickData& tick) const {
  return tick.tick != last_sent_tick_ &&
         (last_sent_tick_ < 0 || tick.tick - last_sent_tick_ >= ticks_per_message_);
}

std::optional<WireMessage> WatchComposer::compose(const TickData& tick, const std::string& watch_id,
                                                  bool flush) {
  // By area or budget, once the tick has what that needs (a watch updated to choose
  // starts with the next tick).
  const bool choosing =
      settings_.selective() && tick.quantised &&
      (settings_.compact || tick.frame_entries.size() == tick.quantised->frames.size());
  const bool with_frames = !choosing || choose(tick);
  if (!with_frames && !flush) return std::nullopt;  // no frame due or affordable

  static const TickData::Frames kNoFrames{std::make_shared<const std::string>(), 0};
  TickData::Frames frames = kNoFrames;
  std::size_t frame_count = 0;
  if (settings_.compact) {
    compact::StreamEncoder::agesAt(tick.tick, &compact_);
    if (with_frames) frame_count = encodeCompact(tick, choosing);
  } else if (choosing && with_frames) {
    auto chosen = std::make_shared<std::string>();
    for (const std::uint32_t i : choice_.send) tick.frame_entries.appendTo(*chosen, i);
    frames = {std::move(chosen), choice_.send.size()};
    frame_count = choice_.send.size();
  } else if (!choosing) {
    frames = tick.framesOf(settings_.characters);
    frame_count = frames.count;
  }
  const bool first = last_sent_tick_ < 0;
  last_skipped_ =
      first
          ? 0
          : static_cast<std::uint32_t>(std::max<std::int64_t>(0, tick.tick - last_sent_tick_ - 1));
  WireMessage message =
      watchMessage(tick, frames, batch_, last_skipped_, first,
                   settings_.compact ? &compact_ : nullptr, first ? watch_id : "");
  if (choosing) {
    if (!with_frames) choice_ = {};
    selector_.sent(tick, choice_, message.size());
    area_members_.clear();
    for (const auto* list : {&choice_.send, &choice_.kept}) {
      for (const std::uint32_t i : *list)
        area_members_.push_back(tick.quantised->character_keys[i]);
    }
    std::sort(area_members_.begin(), area_members_.end());
  }
  batch_.clear();
  last_frames_ = frame_count;
  last_sent_tick_ = tick.tick;
  return message;
}

void WatchComposer::nameAsIn(const WatchComposer& other, const compact::Keys& keys) {
  if (settings_.compact) encoder_.nameAsIn(other.encoder_, keys, &compact_);
}

void WatchComposer::queueAwareness(const TickData& tick) {
  if (!tick.quantised) return;  // a world closing before its first tick has none
  for (const std::uint32_t i : awarenessOf(tick)) {
    encoder_.queueAwareness(*tick.quantised, i, &compact_);
    ++batch_.count;
  }
}

const std::vector<std::uint32_t>& WatchComposer::awarenessOf(const TickData& tick) {
  awareness_indices_.clear();
  if (selector_.hasArea()) {
    // The characters in the area at the last message (those sent or held back), each
    // one's changes found by key, then put back in order of occurrence.
    if (!tick.quantised) return awareness_indices_;
    const auto& by_character = tick.quantised->awareness_by_character;
    for (const std::uint32_t member : area_members_) {
      auto it = std::lower_bound(by_character.begin(), by_character.end(),
                                 std::pair<std::uint32_t, std::uint32_t>{member, 0});
      for (; it != by_character.end() && it->first == member; ++it) {
        if (settings_.watches(tick.awareness[it->second].character_id()))
          awareness_indices_.push_back(it->second);
      }
    }
    std::sort(awareness_indices_.begin(), awareness_indices_.end());
    return awareness_indices_;
  }
  for (std::size_t i = 0; i < tick.awareness.size(); ++i) {
    if (settings_.watches(tick.awareness[i].character_id()))
      awareness_indices_.push_back(static_cast<std::uint32_t>(i));
  }
  return awareness_indices_;
}

bool WatchComposer::inArea(const TickData& tick, const std::string& character) const {
  if (!tick.quantised) return false;
  // The area's characters at the last message, by key; their ids from this tick's names
  // (one that has left the world is in none of them).
  return std::any_of(area_members_.begin(), area_members_.end(), [&](std::uint32_t member) {
    const std::string* id = tick.quantised->findName(member);
    return id != nullptr && *id == character;
  });
}

const std::vector<std::uint32_t>* WatchComposer::watched(const TickData& tick) {
  if (settings_.characters.empty()) return nullptr;
  indices_.clear();
  const auto& frames = tick.frames->frames();
  for (int i = 0; i < frames.size(); ++i) {
    if (settings_.characters.contains(frames[i].character_id()))
      indices_.push_back(static_cast<std::uint32_t>(i));
  }
  return &indices_;
}

bool WatchComposer::choose(const TickData& tick) {
  // What the message holds besides frames: its framing (at most this much), the queued
  // entries, and a compact stream's queued ids and awareness changes.
  constexpr std::size_t kFramingBytes = 96;
  const std::size_t fixed = kFramingBytes + batch_.awareness.size() + batch_.events.size() +
                            batch_.contacts.size() +
                            (settings_.compact ? compact_.ByteSizeLong() : 0);
  const auto cost = [&](std::uint32_t i) -> std::size_t {
    return settings_.compact ? encoder_.recordBytes(*tick.quantised, i)
                             : tick.frame_entries.sizeOf(i);
  };
  return selector_.choose(tick, watched(tick), cost, fixed, batch_.count > 0, choice_);
}

// compact_ holds the ids and awareness changes queued since the last message; the records
// join them: the chosen ones, or every watched character's.
std::size_t WatchComposer::encodeCompact(const TickData& tick, bool chosen) {
  if (!tick.quantised) return 0;
  const compact::TickFrames& frames = *tick.quantised;
  if (chosen) {
    encoder_.encode(frames, choice_.send, choice_.kept, &compact_);
    return choice_.send.size();
  }
  const std::vector<std::uint32_t>* indices = watched(tick);
  if (indices == nullptr) {
    encoder_.encodeAll(frames, &compact_);
    return frames.frames.size();
  }
  encoder_.encode(frames, *indices, {}, &compact_);
  return indices->size();
}

}  // namespace gazecast::service
