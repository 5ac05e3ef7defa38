#include "ftc/dds/nodes.h"

namespace ftc::bus {

int FollowerNode::RunRealtime() {
  rt_->Finish(AgentState::kFailed, -1, "real-time mode is not available in this build");
  return kExitFailed;
}
int LeaderNode::RunRealtime() {
  rt_->Finish(AgentState::kFailed, -1, "real-time mode is not available in this build");
  return kExitFailed;
}
int PlantNode::RunRealtime() {
  rt_->Finish(AgentState::kFailed, -1, "real-time mode is not available in this build");
  return kExitFailed;
}

}  // namespace ftc::bus
