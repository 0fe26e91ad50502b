#pragma once
// TracePlot: `gazecast-sim SCENE --plot FILE.svg`. Every character's eye, head and shoulder
// angles over the whole run, the way an eye tracker's record is drawn (compare the paper's
// Figures 5-7): a yaw panel (the gaze in the body, the head in the body, the eyes in the head,
// the shoulders) and a pitch panel (gaze, head, eyes), over bands that mark each look by its
// class and channel, with the blinks (R20) ticked along the top.

#include "gazecast/types.hpp"

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace gazecast {

class TracePlot {
 public:
  void add(const StepResult& result);
  /// A standalone SVG document.
  void write(std::ostream& out) const;

 private:
  struct Sample {
    double t;
    double gaze_yaw, head_yaw, eye_yaw, shoulder_yaw;  // deg: in the body, the eyes in the head
    double gaze_pitch, head_pitch, eye_pitch;
    bool blink;  // the lids more than half shut
    std::uint64_t look_seq;
    bool has_focus;
    LookClass look;
    Source source;
  };
  std::vector<std::string> characters_;  // in the order they first appear
  std::map<std::string, std::vector<Sample>> samples_;
};

}  // namespace gazecast
