//! Sorted neighbour lists: RVO2's `insertAgentNeighbor` / `insertObstacleNeighbor`.
//!
//! A list holds `(squared distance, index)` pairs in ascending distance. Insertion is an
//! insertion sort that moves an entry only past *strictly* larger distances, so entries with
//! equal distances keep the order in which the kd-tree visited them. That visiting order is
//! part of RVO2's observable behaviour (the ORCA lines, and therefore the linear programs,
//! are processed in list order), so it is reproduced exactly.
//!
//! The lists are plain `Vec`s owned by the simulator and reused for every solve, so no
//! allocation happens after the first steps.

/// `(squared distance, index)` pairs in ascending distance.
pub(crate) type NeighborList = Vec<(f32, usize)>;

/// Offers agent `index` at `dist_sq` (already known to be `< *range_sq`) to a list that
/// keeps at most `max_neighbors >= 1` entries. When the list is full the farthest entry is
/// evicted and `*range_sq` shrinks to the new farthest distance.
#[inline]
pub(crate) fn insert_agent(
    list: &mut NeighborList,
    max_neighbors: usize,
    dist_sq: f32,
    index: usize,
    range_sq: &mut f32,
) {
    if list.len() < max_neighbors {
        list.push((dist_sq, index));
    }
    let mut i = list.len() - 1;
    while i != 0 && dist_sq < list[i - 1].0 {
        list[i] = list[i - 1];
        i -= 1;
    }
    list[i] = (dist_sq, index);
    if list.len() == max_neighbors {
        *range_sq = list[list.len() - 1].0;
    }
}

/// Inserts obstacle edge `index` at `dist_sq` into an unbounded sorted list.
#[inline]
pub(crate) fn insert_obstacle(list: &mut NeighborList, dist_sq: f32, index: usize) {
    list.push((dist_sq, index));
    let mut i = list.len() - 1;
    while i != 0 && dist_sq < list[i - 1].0 {
        list[i] = list[i - 1];
        i -= 1;
    }
    list[i] = (dist_sq, index);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_keep_visiting_order_and_full_list_shrinks_range() {
        let mut list = NeighborList::new();
        let mut range = 100.0f32;
        for (d, i) in [(4.0, 0), (1.0, 1), (4.0, 2), (4.0, 3)] {
            if d < range {
                insert_agent(&mut list, 3, d, i, &mut range);
            }
        }
        // Full after three entries: range became 4, so agent 3 (also at 4) was refused.
        assert_eq!(list, vec![(1.0, 1), (4.0, 0), (4.0, 2)]);
        assert_eq!(range, 4.0);
        // A strictly closer one evicts the farthest (the later of the tied pair).
        insert_agent(&mut list, 3, 2.0, 9, &mut range);
        assert_eq!(list, vec![(1.0, 1), (2.0, 9), (4.0, 0)]);
        assert_eq!(range, 4.0);
    }

    #[test]
    fn obstacle_list_is_sorted_and_stable() {
        let mut list = NeighborList::new();
        for (d, i) in [(3.0, 0), (1.0, 1), (3.0, 2), (0.5, 3)] {
            insert_obstacle(&mut list, d, i);
        }
        assert_eq!(list, vec![(0.5, 3), (1.0, 1), (3.0, 0), (3.0, 2)]);
    }
}
