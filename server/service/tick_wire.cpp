#include "tick_wire.hpp"

#include "convert.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/wire_format_lite.h>

namespace gazecast::service {
namespace {

using google::protobuf::internal::WireFormatLite;

TickData::Frames serialise(const pb::WorldTick& all, const CharacterSet& characters) {
  if (characters.empty()) {  // every character: the frames as they are, without a copy
    return {std::make_shared<const std::string>(all.SerializeAsString()),
            static_cast<std::size_t>(all.frames_size())};
  }
  pb::WorldTick subset;
  for (const auto& f : all.frames()) {
    if (characters.contains(f.character_id())) *subset.add_frames() = f;
  }
  return {std::make_shared<const std::string>(subset.SerializeAsString()),
          static_cast<std::size_t>(subset.frames_size())};
}

// Bytes shared with the tick: the slice keeps the string alive until gRPC has sent it.
grpc::Slice sharedSlice(const std::shared_ptr<const std::string>& bytes) {
  auto* keep = new std::shared_ptr<const std::string>(bytes);
  return grpc::Slice(
      const_cast<char*>((*keep)->data()), (*keep)->size(),
      [](void* user) { delete static_cast<std::shared_ptr<const std::string>*>(user); }, keep);
}

std::unique_ptr<google::protobuf::Arena> frameArena() {
  google::protobuf::ArenaOptions options;
  options.start_block_size = 64 << 10;  // some 150 frames
  options.max_block_size = 1 << 20;
  return std::make_unique<google::protobuf::Arena>(options);
}

}  // namespace

TickData::TickData()
    : arena(frameArena()),
      frames(google::protobuf::Arena::CreateMessage<pb::WorldTick>(arena.get())) {}

TickData::TickData(const TickData& other)
    : tick(other.tick),
      t_s(other.t_s),
      decided_at(other.decided_at),
      arena(frameArena()),
      frames(google::protobuf::Arena::CreateMessage<pb::WorldTick>(arena.get())),
      frames_by_set(other.frames_by_set),
      quantised(other.quantised),
      frame_entries(other.frame_entries),
      positions(other.positions),
      ground(other.ground),
      events(other.events),
      awareness(other.awareness),
      contacts(other.contacts),
      events_wire(other.events_wire),
      awareness_wire(other.awareness_wire),
      contacts_wire(other.contacts_wire) {
  *frames = *other.frames;
}

namespace {

// What compact streams and areas of interest read: the frames quantised, the positions
// bucketed.
void quantiseFrames(TickData& data, compact::Keys& keys) {
  data.quantised = std::make_shared<const compact::TickFrames>(
      compact::quantise(*data.frames, data.awareness, keys));
  data.ground = std::make_shared<const GroundGrid>(data.positions);
}

// A length-delimited field's tag and length, `size` bytes of it to follow.
void appendFieldHead(std::string& out, int field, std::size_t size) {
  std::uint8_t bytes[10];  // two varint32s, 5 bytes at most each
  auto* end = google::protobuf::io::CodedOutputStream::WriteVarint32ToArray(
      WireFormatLite::MakeTag(field, WireFormatLite::WIRETYPE_LENGTH_DELIMITED), bytes);
  end = google::protobuf::io::CodedOutputStream::WriteVarint32ToArray(
      static_cast<std::uint32_t>(size), end);
  out.append(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(end - bytes));
}

// Each message as a WorldTick entry of field `field`: tag, length, bytes.
template <typename Messages>
WireItems entriesOf(const Messages& messages, int field) {
  WireItems items;
  items.ends.reserve(messages.size());
  {
    google::protobuf::io::StringOutputStream stream(&items.wire);
    google::protobuf::io::CodedOutputStream out(&stream);
    for (const auto& m : messages) {
      (void)m.ByteSizeLong();  // WriteMessage writes the cached size
      WireFormatLite::WriteMessage(field, m, &out);
      items.ends.push_back(static_cast<std::uint32_t>(out.ByteCount()));
    }
  }  // the streams hand the string back, cut to what was written
  return items;
}

}  // namespace

void TickData::serialiseEntries() {
  awareness_wire = entriesOf(awareness, pb::WorldTick::kAwarenessFieldNumber);
  events_wire = entriesOf(events, pb::WorldTick::kEventsFieldNumber);
  contacts_wire = entriesOf(contacts, pb::WorldTick::kContactsFieldNumber);
}

TickData::Frames TickData::framesOf(const CharacterSet& characters) const {
  const auto it = frames_by_set.find(characters);
  return it != frames_by_set.end() ? it->second : serialise(*frames, characters);
}

TickPtr encodeTick(const StepResult& result, const std::vector<const CharacterSet*>& sets,
                   TickNeeds needs, TaskRunner* runner) {
  auto data = std::make_shared<TickData>();
  data->tick = result.tick;
  data->t_s = result.t;
  // Two independent halves, side by side when a second thread is free: an awaited event's
  // watcher is served after both (and its compact frames after the quantising that needs
  // both).
  const auto frames = [&] {
    data->frames->mutable_frames()->Reserve(static_cast<int>(result.frames.size()));
    data->positions.reserve(result.frames.size());
    for (const Frame& frame : result.frames) {
      convert::toProto(frame, data->frames->add_frames());
      data->positions.push_back(frame.body_position);
    }
    for (const CharacterSet* set : sets) {
      if (!data->frames_by_set.contains(*set))
        data->frames_by_set.emplace(*set, serialise(*data->frames, *set));
    }
  };
  const auto entries = [&] {
    data->events.resize(result.events.size());
    for (std::size_t i = 0; i < result.events.size(); ++i) {
      convert::toProto(result.events[i], &data->events[i]);
    }
    data->awareness.resize(result.awareness.size());
    for (std::size_t i = 0; i < result.awareness.size(); ++i) {
      convert::toProto(result.awareness[i], &data->awareness[i]);
    }
    data->contacts.resize(result.contacts.size());
    for (std::size_t i = 0; i < result.contacts.size(); ++i) {
      convert::toProto(result.contacts[i], &data->contacts[i]);
    }
    data->serialiseEntries();
  };
  if (runner != nullptr && runner->threads() > 1) {
    runner->run(2, TaskFn([&](std::size_t half) { half == 0 ? frames() : entries(); }));
  } else {
    frames();
    entries();
  }
  if (needs.keys != nullptr) {
    quantiseFrames(*data, *needs.keys);
  }
  if (needs.frame_entries) {
    data->frame_entries = entriesOf(data->frames->frames(), pb::WorldTick::kFramesFieldNumber);
  }
  return data;
}

TickPtr withFrames(const TickPtr& tick, const CharacterSet& characters) {
  if (tick->frames_by_set.contains(characters)) return tick;
  auto copy = std::make_shared<TickData>(*tick);
  copy->frames_by_set.emplace(characters, serialise(*copy->frames, characters));
  return copy;
}

TickPtr withNeeds(const TickPtr& tick, TickNeeds needs) {
  const bool quantise = needs.keys != nullptr && !tick->quantised;
  const bool entries =
      needs.frame_entries && tick->frame_entries.size() == 0 && tick->frames->frames_size() > 0;
  if (!quantise && !entries) return tick;
  auto copy = std::make_shared<TickData>(*tick);
  if (quantise) {
    quantiseFrames(*copy, *needs.keys);
  }
  if (entries) {
    copy->frame_entries = entriesOf(copy->frames->frames(), pb::WorldTick::kFramesFieldNumber);
  }
  return copy;
}

TickPtr closingTick(const TickPtr& last, const StepResult& end, compact::Keys& keys) {
  auto data = last ? std::make_shared<TickData>(*last) : std::make_shared<TickData>();
  if (!last) data->frames_by_set.emplace(CharacterSet{}, serialise(*data->frames, {}));
  data->tick = end.tick;
  data->t_s = end.t;
  data->events.assign(end.events.size(), {});
  for (std::size_t i = 0; i < end.events.size(); ++i)
    convert::toProto(end.events[i], &data->events[i]);
  data->awareness.assign(end.awareness.size(), {});
  for (std::size_t i = 0; i < end.awareness.size(); ++i)
    convert::toProto(end.awareness[i], &data->awareness[i]);
  data->contacts.assign(end.contacts.size(), {});
  for (std::size_t i = 0; i < end.contacts.size(); ++i)
    convert::toProto(end.contacts[i], &data->contacts[i]);
  data->serialiseEntries();
  if (data->quantised) {  // the last tick's frames, with the closing awareness changes
    data->quantised = std::make_shared<const compact::TickFrames>(
        compact::quantise(*data->frames, data->awareness, keys));
  }
  return data;
}

void toProto(const StepResult& result, pb::WorldTick* out) {
  out->set_tick(result.tick);
  out->set_t_s(result.t);
  for (const Frame& frame : result.frames) convert::toProto(frame, out->add_frames());
  for (const auto& a : result.awareness) convert::toProto(a, out->add_awareness());
  for (const auto& e : result.events) convert::toProto(e, out->add_events());
  for (const auto& c : result.contacts) convert::toProto(c, out->add_contacts());
}

WireMessage watchMessage(const TickData& tick, const TickData::Frames& frames,
                         const WireBatch& batch, std::uint32_t skipped_ticks, bool initial_state,
                         pb::CompactFrames* compact, const std::string& watch_id) {
  // The rest of the WorldTick in field order: tick, t_s, then the entries.
  pb::WorldTick clock;
  clock.set_tick(tick.tick);
  clock.set_t_s(tick.t_s);
  const std::string rest_wire =
      clock.SerializeAsString() + batch.awareness + batch.events + batch.contacts;
  pb::WatchResponse trailer;
  trailer.set_skipped_ticks(skipped_ticks);
  trailer.set_initial_state(initial_state);
  trailer.set_watch_id(watch_id);

  // The `tick` field's tag and length, then its two parts: shared frames, then the rest.
  std::string head;
  appendFieldHead(head, pb::WatchResponse::kTickFieldNumber,
                  frames.wire->size() + rest_wire.size());
  std::string tail = rest_wire + trailer.SerializeAsString();
  if (compact != nullptr) {
    // Field `compact` written here, and then emptied (sent once) but not freed: the
    // stream's next message reuses its arrays.
    const std::size_t size = compact->ByteSizeLong();
    appendFieldHead(tail, pb::WatchResponse::kCompactFieldNumber, size);
    const std::size_t at = tail.size();
    tail.resize(at + size);
    compact->SerializeWithCachedSizesToArray(reinterpret_cast<std::uint8_t*>(tail.data() + at));
    compact->Clear();
  }
  return {std::move(head), frames.wire, std::move(tail)};
}

grpc::ByteBuffer toByteBuffer(const WireMessage& message) {
  grpc::Slice slices[3] = {grpc::Slice(message.head), sharedSlice(message.frames),
                           grpc::Slice(message.tail)};
  return grpc::ByteBuffer(slices, 3);
}

}  // namespace gazecast::service
