#include "robot/node/peer_table.h"

#include <chrono>

namespace cartomatic::node {

PeerTable::PeerTable(int own_robot, const PeerTableOptions& options)
    : own_(own_robot), options_(options) {}

void PeerTable::Update(const PeerState& state) {
  if (state.robot == own_) return;
  auto [it, first] = peers_.try_emplace(state.robot);
  Peer& p = it->second;
  // Out of order, unless far older (the peer's clock restarted).
  if (!first && state.stamp < p.state.stamp &&
      state.stamp > p.state.stamp - std::chrono::seconds(1)) {
    return;
  }
  const bool restarted = !first && state.stamp < p.state.stamp;
  const Time still_since = p.state.still_since;
  p.state = state;
  p.lost = false;
  if (first || restarted ||
      (state.pose.translation() - p.anchor).norm() > options_.still_distance) {
    p.anchor = state.pose.translation();
    p.state.still_since = state.stamp;
  } else {
    p.state.still_since = still_since;
  }
}

void PeerTable::MarkLost(int robot) {
  auto it = peers_.find(robot);
  if (it != peers_.end()) it->second.lost = true;
}

std::vector<PeerState> PeerTable::Active(Time now) const {
  std::vector<PeerState> active;
  for (const auto& [id, peer] : peers_) {
    if (!peer.lost && ToSeconds(now) - ToSeconds(peer.state.stamp) <= options_.timeout) {
      active.push_back(peer.state);
    }
  }
  return active;
}

void PeerTable::RebaseTime(Duration shift) {
  for (auto& [id, peer] : peers_) {
    peer.state.stamp += shift;
    peer.state.still_since += shift;
  }
}

}  // namespace cartomatic::node
