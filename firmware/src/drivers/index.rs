//! The length encoder's index mark from the hardware's two captures of
//! its pulse: the rising edge (entering the pulse) and the falling edge
//! (leaving it), each latching the count. A pulse wider than one count
//! puts the rising edge at its lower end when counting up and at its upper
//! end when counting down, so a reference on the rising edge alone would
//! move by the pulse's width between passes in opposite directions. The
//! pulse's lower edge is met as the rising edge counting up and as the
//! falling edge counting down: that one physical edge is the mark,
//! whatever the pulse's width.

/// The count of the mark (the first count of the index pulse) from this
/// sample's captures, given the counter at the sample before (`last`) and
/// now (`count`): the rising capture while counting up, the falling
/// capture plus one while counting down. `None` without the capture of
/// that edge, or with the count still (a capture then belongs to a
/// reversal inside the pulse, whose edge cannot be told).
pub fn mark_count(last: i32, count: i32, rise: Option<i32>, fall: Option<i32>) -> Option<i32> {
    match count.cmp(&last) {
        core::cmp::Ordering::Greater => rise,
        core::cmp::Ordering::Less => fall.map(|f| f.wrapping_add(1)),
        core::cmp::Ordering::Equal => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pulse over counts 700 to 703 (4 wide): up, the rising edge is at
    /// 700 and the falling at 704; down, the rising at 703 and the falling
    /// at 699. Both directions give 700.
    #[test]
    fn the_same_edge_both_ways() {
        assert_eq!(mark_count(698, 702, Some(700), None), Some(700));
        assert_eq!(mark_count(698, 705, Some(700), Some(704)), Some(700));
        assert_eq!(
            mark_count(705, 702, Some(703), None),
            None,
            "the upper edge"
        );
        assert_eq!(mark_count(702, 698, None, Some(699)), Some(700));
        assert_eq!(mark_count(705, 698, Some(703), Some(699)), Some(700));
        assert_eq!(mark_count(700, 700, Some(700), Some(699)), None);
    }
}
