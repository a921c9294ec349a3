//! The communication graph over the UAVs still linked (model.md sections 1-2).

use super::lanes::{LANES, M64x4};
use super::params::Topology;
use crate::{each_lane, mask};
use serde::{Deserialize, Serialize};

/// Agent i's neighbours: the head of its outgoing link and the tail of its incoming link.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Neighbours {
    /// j with a link i -> j (i's successor).
    pub succ: Option<usize>,
    /// j with a link j -> i (i's predecessor).
    pub pred: Option<usize>,
}

/// Links in index order between the members of the graph (`linked[i]`): the chain 1-2, ...,
/// and for the ring the closing link from the last member to the first.
/// A lost UAV stays a member until its loss is detected, so its neighbours keep using its last
/// received state; afterwards its predecessor and successor become neighbours.
pub fn neighbours(topology: Topology, linked: &[bool]) -> Vec<Neighbours> {
    let members: Vec<usize> = (0..linked.len()).filter(|&i| linked[i]).collect();
    let mut out = vec![Neighbours::default(); linked.len()];
    for pair in members.windows(2) {
        out[pair[0]].succ = Some(pair[1]);
        out[pair[1]].pred = Some(pair[0]);
    }
    if topology == Topology::Ring && members.len() >= 2 {
        let (first, last) = (members[0], members[members.len() - 1]);
        out[last].succ = Some(first);
        out[first].pred = Some(last);
    }
    out
}

/// The graph as the formation keeps it: each agent's neighbours (what is serialized) and, derived
/// from them whenever they are set, the same in blocks of `LANES` agents for the RK4 stages
/// (`NeighbourLanes`). The only way to build one is from the agents' neighbours, so the two
/// always agree.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "Vec<Neighbours>", into = "Vec<Neighbours>")]
pub struct Links {
    agents: Vec<Neighbours>,
    blocks: Vec<NeighbourLanes>,
    /// The farthest any agent's neighbour is, in blocks around the ring of blocks (`reach`).
    reach: usize,
}

/// The neighbours of agents `LANES b .. LANES b + LANES` side by side: their indices (an agent
/// without that neighbour, or a lane past the last agent, names its own lane: a readable entry
/// whose value the masks discard) and which of them exist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighbourLanes {
    pub succ: [usize; LANES],
    pub pred: [usize; LANES],
    pub has_succ: M64x4,
    pub has_pred: M64x4,
    /// Every lane that has a successor has the next agent (`succ[k] = LANES b + k + 1`; for the
    /// last block's last lane, agent 0, a ring's closing link): the common case, which the stage
    /// reads as a shift of the blocks instead of lane by lane (a lane without a successor reads
    /// whatever the shift gives, which its mask discards).
    pub succ_is_next: bool,
    /// Every lane that has a predecessor has the previous agent (`pred[k] = LANES b + k - 1`;
    /// for block 0's lane 0, the last block's last lane).
    pub pred_is_previous: bool,
}

impl From<Vec<Neighbours>> for Links {
    fn from(agents: Vec<Neighbours>) -> Self {
        let count = agents.len().div_ceil(LANES);
        let blocks = (0..count)
            .map(|b| {
                let at = |k: usize| agents.get(LANES * b + k).copied().unwrap_or_default();
                let lanes: [Neighbours; LANES] = each_lane!(|k| at(k));
                let own = |k: usize| LANES * b + k;
                // The agents a shift of the blocks gives lane k (`OrbitBlocks::phi_after` and
                // `phi_before`): the next and the previous lane, across into the neighbouring
                // block, and from the last block round to the first.
                let (next, previous) = ((b + 1) % count, (b + count - 1) % count);
                let after = |k: usize| if k + 1 < LANES { own(k) + 1 } else { LANES * next };
                let before = |k: usize| if k > 0 { own(k) - 1 } else { LANES * previous + LANES - 1 };
                NeighbourLanes {
                    succ: each_lane!(|k| lanes[k].succ.unwrap_or(own(k))),
                    pred: each_lane!(|k| lanes[k].pred.unwrap_or(own(k))),
                    has_succ: mask!(|k| lanes[k].succ.is_some()),
                    has_pred: mask!(|k| lanes[k].pred.is_some()),
                    succ_is_next: lanes.iter().enumerate().all(|(k, nb)| nb.succ.is_none_or(|j| j == after(k))),
                    pred_is_previous: lanes.iter().enumerate().all(|(k, nb)| nb.pred.is_none_or(|j| j == before(k))),
                }
            })
            .collect();
        // Around the ring of blocks: a ring's closing link joins the last block to the first.
        let block_distance = |i: usize, j: usize| {
            let d = (i / LANES).abs_diff(j / LANES);
            d.min(count - d)
        };
        let reach = (agents.iter().enumerate())
            .flat_map(|(i, nb)| [nb.succ, nb.pred].into_iter().flatten().map(move |j| block_distance(i, j)))
            .max()
            .unwrap_or(0);
        Links { agents, blocks, reach }
    }
}

impl From<Links> for Vec<Neighbours> {
    fn from(links: Links) -> Self {
        links.agents
    }
}

impl std::ops::Deref for Links {
    type Target = [Neighbours];
    fn deref(&self) -> &[Neighbours] {
        &self.agents
    }
}

impl Links {
    /// Agents `LANES b ..` in lanes.
    #[inline(always)]
    pub fn block(&self, b: usize) -> &NeighbourLanes {
        &self.blocks[b]
    }

    /// How many blocks apart an agent and its neighbours are at most, counted around the ring of
    /// blocks (from the last block on to the first): 1 while every neighbour is in the same or
    /// an adjacent block (the formation's order, with a few lost UAVs skipped), 0 without links.
    /// A block's rates read nothing farther (the pooled step's halos, `pooled_step.rs`).
    pub fn reach(&self) -> usize {
        self.reach
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_relinks_around_a_lost_member() {
        let n = neighbours(Topology::Chain, &[true, true, false, true]);
        assert_eq!(n[1].succ, Some(3));
        assert_eq!(n[3].pred, Some(1));
        assert_eq!(n[0].pred, None);
        assert_eq!(n[3].succ, None);
    }

    #[test]
    fn ring_closes_the_chain() {
        let n = neighbours(Topology::Ring, &[true, true, true, false]);
        assert_eq!(n[2].succ, Some(0));
        assert_eq!(n[0].pred, Some(2));
        assert_eq!(neighbours(Topology::Ring, &[false, true])[1], Neighbours::default());
    }

    /// Losing the first member of a ring re-links the last to the second (4 -> 2); of a chain,
    /// the second becomes its head. The lost member keeps no neighbours.
    #[test]
    fn losing_the_first_member_relinks_around_it() {
        let ring = neighbours(Topology::Ring, &[false, true, true, true]);
        assert_eq!(ring[3], Neighbours { succ: Some(1), pred: Some(2) });
        assert_eq!(ring[1], Neighbours { succ: Some(2), pred: Some(3) });
        assert_eq!(ring[0], Neighbours::default());
        let chain = neighbours(Topology::Chain, &[false, true, true, true]);
        assert_eq!(chain[1], Neighbours { succ: Some(2), pred: None });
        assert_eq!(chain[3], Neighbours { succ: None, pred: Some(2) });
    }

    /// The lanes name the same neighbours as the agents, block by block, and own lanes where
    /// there is none (the ends of a chain, a lost member, the lanes past the last agent); a
    /// serialized graph comes back with the same lanes.
    #[test]
    fn the_lanes_are_the_agents_neighbours() {
        for topology in [Topology::Chain, Topology::Ring] {
            let links = Links::from(neighbours(topology, &[true, true, false, true, true, true, false]));
            for (i, nb) in links.iter().copied().enumerate().chain([(7, Neighbours::default())]) {
                let (lanes, k) = (links.block(i / LANES), i % LANES);
                assert_eq!((lanes.has_succ.lane(k), lanes.has_pred.lane(k)), (nb.succ.is_some(), nb.pred.is_some()));
                assert_eq!((lanes.succ[k], lanes.pred[k]), (nb.succ.unwrap_or(i), nb.pred.unwrap_or(i)), "agent {i}");
            }
            // Which blocks a shift reads (successors, predecessors): a lane without that
            // neighbour does not count, and the shift goes on from the last block to the first.
            let ring = topology == Topology::Ring;
            let shifted = |links: &Links| -> Vec<(bool, bool)> {
                links.blocks.iter().map(|b| (b.succ_is_next, b.pred_is_previous)).collect()
            };
            // 1 -> 3 (2 is no member); in the ring 5 -> 0, not the 6 a shift gives; 0's
            // predecessor 5 is not lane 7 either.
            assert_eq!(shifted(&links), [(false, false), (!ring, true)], "{topology:?}");
            // Nine in a row: the chain's ends have no neighbour beyond; the ring's 8 -> 0 and
            // 0 <- 8 are not the lanes a shift gives (9, and 11 of the last block).
            let full = Links::from(neighbours(topology, &[true; 9]));
            assert_eq!(shifted(&full), [(true, !ring), (true, true), (!ring, true)], "{topology:?}: 9");
            // Eight: the ring's closing link is the shift from the last block to the first.
            let eight = Links::from(neighbours(topology, &[true; 8]));
            assert_eq!(shifted(&eight), [(true, true), (true, true)], "{topology:?}: 8");
            // 4 -> 5; 5 -> nothing (chain) or 0 (ring); 6 is no member; lane 7 is past the end.
            let closing = if topology == Topology::Ring { 0 } else { 5 };
            assert_eq!(links.block(1).succ, [5, closing, 6, 7], "{topology:?}");
            let bytes = postcard::to_allocvec(&links).expect("serializes");
            assert_eq!(postcard::from_bytes::<Links>(&bytes).expect("deserializes"), links);
        }
    }

    /// The reach: adjacent blocks (1) in the formation's order, a ring's closing link included;
    /// a few lost members in a row skipped still reach the next block; eight in a row, two
    /// blocks; no links, 0.
    #[test]
    fn the_reach_counts_blocks_around_the_ring() {
        for topology in [Topology::Chain, Topology::Ring] {
            assert_eq!(Links::from(neighbours(topology, &[true; 40])).reach(), 1, "{topology:?}");
            let mut linked = [true; 40];
            linked[5..9].fill(false); // 4 -> 9: blocks 1 and 2
            assert_eq!(Links::from(neighbours(topology, &linked)).reach(), 1, "{topology:?}: 4 lost");
            linked[9..13].fill(false); // 4 -> 13: blocks 1 and 3
            assert_eq!(Links::from(neighbours(topology, &linked)).reach(), 2, "{topology:?}: 8 lost");
            assert_eq!(Links::from(neighbours(topology, &[false; 40])).reach(), 0, "{topology:?}: none");
        }
        // A ring of 40 whose first 12 are lost: the closing link 39 -> 12 joins blocks 9 and 3,
        // four blocks apart around the ring of ten (six the other way).
        let mut linked = [true; 40];
        linked[..12].fill(false);
        assert_eq!(Links::from(neighbours(Topology::Ring, &linked)).reach(), 4);
        assert_eq!(Links::from(neighbours(Topology::Chain, &linked)).reach(), 1);
    }

    /// A full ring of 2: each member is the other's successor and predecessor (two links between
    /// the same agents); a lone member has none, in either topology.
    #[test]
    fn the_smallest_graphs() {
        let two = neighbours(Topology::Ring, &[true, true]);
        assert_eq!(two, vec![Neighbours { succ: Some(1), pred: Some(1) }, Neighbours { succ: Some(0), pred: Some(0) }]);
        let chain = neighbours(Topology::Chain, &[true, true]);
        assert_eq!(chain, vec![Neighbours { succ: Some(1), pred: None }, Neighbours { succ: None, pred: Some(0) }]);
        for topology in [Topology::Chain, Topology::Ring] {
            assert_eq!(neighbours(topology, &[false, true, false]), vec![Neighbours::default(); 3]);
        }
    }
}
