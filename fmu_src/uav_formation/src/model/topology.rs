//! The communication graph over the UAVs still linked (model.md sections 1-2).

use super::params::Topology;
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
