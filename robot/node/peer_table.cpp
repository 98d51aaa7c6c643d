#include "robot/node/peer_table.h"

#include <chrono>

namespace cartomatic::node {

PeerTable::PeerTable(int own_robot, const PeerTableOptions& options)
    : own_(own_robot), options_(options) {}

void PeerTable::Update(const PeerState& state) {
  if (state.robot == own_) return;
  Peer& p = peers_[state.robot];
  // Out of order, unless far older (the peer's clock restarted).
  if (state.stamp < p.state.stamp && state.stamp > p.state.stamp - std::chrono::seconds(1)) return;
  p.state = state;
  p.lost = false;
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
  for (auto& [id, peer] : peers_) peer.state.stamp += shift;
}

}  // namespace cartomatic::node
