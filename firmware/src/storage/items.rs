//! The stored state in RAM: the latest committed value of every item the
//! log holds, known keys and unknown ones alike (an item a newer firmware
//! wrote is kept and written again at the next compaction).

use heapless::Vec;

/// Most items the store keeps (the schema's keys, the zero and tare, and
/// room for keys of newer firmware).
pub const MAX_ITEMS: usize = 56;

/// Items by id, each a value as f64 bits, sorted by id.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Items(Vec<(u8, u64), MAX_ITEMS>);

/// More distinct items than [`MAX_ITEMS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Full;

impl Items {
    /// No items.
    pub const fn new() -> Self {
        Items(Vec::new())
    }

    /// The value of item `id`.
    pub fn get(&self, id: u8) -> Option<f64> {
        self.position(id).ok().map(|i| f64::from_bits(self.0[i].1))
    }

    /// Sets item `id`.
    pub fn set(&mut self, id: u8, v: f64) -> Result<(), Full> {
        match self.position(id) {
            Ok(i) => {
                self.0[i].1 = v.to_bits();
                Ok(())
            }
            Err(i) => self.0.insert(i, (id, v.to_bits())).map_err(|_| Full),
        }
    }

    /// Whether item `id` holds exactly `v` (bit for bit).
    pub fn holds(&self, id: u8, v: f64) -> bool {
        self.position(id).is_ok_and(|i| self.0[i].1 == v.to_bits())
    }

    /// The items of `self` that `old` does not hold at the same value (bit
    /// for bit), by id: one walk of both sorted lists.
    pub fn changed_from<'a>(&'a self, old: &'a Items) -> impl Iterator<Item = (u8, f64)> + 'a {
        let mut cursor = 0;
        self.iter()
            .filter(move |&(id, v)| !old.holds_from(&mut cursor, id, v))
    }

    /// The `j`-th item by id.
    pub fn entry(&self, j: usize) -> Option<(u8, f64)> {
        self.0.get(j).map(|&(id, b)| (id, f64::from_bits(b)))
    }

    /// [`Items::holds`] for ids asked in increasing order, the search
    /// going on from `cursor` (start it at 0): a walk, not a search each.
    pub fn holds_from(&self, cursor: &mut usize, id: u8, v: f64) -> bool {
        while self.0.get(*cursor).is_some_and(|&(k, _)| k < id) {
            *cursor += 1;
        }
        self.0
            .get(*cursor)
            .is_some_and(|&(k, b)| k == id && b == v.to_bits())
    }

    /// Every item, by id.
    pub fn iter(&self) -> impl Iterator<Item = (u8, f64)> + '_ {
        self.0.iter().map(|&(id, b)| (id, f64::from_bits(b)))
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    fn position(&self, id: u8) -> Result<usize, usize> {
        self.0.binary_search_by_key(&id, |&(k, _)| k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_gets_and_refuses_past_capacity() {
        let mut s = Items::new();
        s.set(7, 1.5).unwrap();
        s.set(3, -0.0).unwrap();
        s.set(7, 2.5).unwrap();
        assert_eq!(s.get(7), Some(2.5));
        assert!(s.holds(3, -0.0) && !s.holds(3, 0.0), "bit for bit");
        assert_eq!(s.iter().map(|(k, _)| k).collect::<Vec<_, 4>>(), [3, 7]);
        for id in 0..MAX_ITEMS as u8 {
            let _ = s.set(100 + id, 0.0);
        }
        assert_eq!(s.len(), MAX_ITEMS);
        assert_eq!(s.set(1, 0.0), Err(Full));
        assert_eq!(s.set(7, 9.0), Ok(()), "an item it holds");
    }

    #[test]
    fn changed_items_are_the_new_and_the_different_ones() {
        let mut old = Items::new();
        for (id, v) in [(2, 1.0), (5, 0.0), (9, 3.0)] {
            old.set(id, v).unwrap();
        }
        let mut new = old.clone();
        new.set(1, 7.0).unwrap();
        new.set(5, -0.0).unwrap();
        new.set(12, 4.0).unwrap();
        let got: Vec<_, 8> = new.changed_from(&old).collect();
        assert_eq!(got, [(1, 7.0), (5, -0.0), (12, 4.0)]);
        assert!(got[1].1.is_sign_negative(), "bit for bit");
        assert_eq!(old.changed_from(&old).count(), 0);
        assert_eq!(old.changed_from(&Items::new()).count(), 3);
    }
}
