//! A fixed-capacity ring buffer of the last `capacity` values pushed, for the delay lines of
//! the simulation (measurement history, input delay) and the observers (past estimates,
//! sent commands).
//!
//! The buffer is allocated once, in [`Ring::new`], and always full: it starts with
//! `capacity` copies of a fill value, and every [`Ring::push`] drops the oldest value. So a
//! delay line needs no "not yet filled" case: before enough pushes it returns the fill value,
//! which is the state (or input) before time 0. Indexing wraps with one comparison instead
//! of a division, because the rings are read several times per simulation step.

/// The last `capacity` values pushed (see the module docs). `back(0)` is the newest,
/// `back(capacity − 1)` the oldest.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring<T> {
    buf: Box<[T]>,
    /// Index in `buf` of the newest value.
    head: usize,
}

impl<T: Copy> Ring<T> {
    /// A ring of `capacity` values, all `fill`. Panics if `capacity` is 0.
    pub fn new(capacity: usize, fill: T) -> Self {
        assert!(capacity > 0, "a ring holds at least one value");
        Self {
            buf: vec![fill; capacity].into_boxed_slice(),
            head: 0,
        }
    }

    /// Number of values held (always the capacity).
    pub fn capacity(&self) -> usize {
        self.buf.len()
    }

    /// Appends `value` as the newest and drops the oldest.
    pub fn push(&mut self, value: T) {
        self.head = self.wrap_forward(self.head + 1);
        self.buf[self.head] = value;
    }

    /// The value pushed `i` pushes ago (0 = the newest); panics unless `i` < capacity.
    pub fn back(&self, i: usize) -> T {
        assert!(i < self.buf.len(), "ring index {i} out of range");
        // head − i modulo len, with i < len: one conditional addition.
        let idx = if self.head >= i {
            self.head - i
        } else {
            self.head + self.buf.len() - i
        };
        self.buf[idx]
    }

    /// The newest value.
    pub fn newest(&self) -> T {
        self.buf[self.head]
    }

    /// The oldest value (pushed `capacity − 1` pushes before the newest).
    pub fn oldest(&self) -> T {
        self.buf[self.wrap_forward(self.head + 1)]
    }

    /// The newest `n` values, oldest first; panics unless `n` ≤ capacity.
    pub fn recent(&self, n: usize) -> impl Iterator<Item = T> + '_ {
        assert!(
            n <= self.buf.len(),
            "{n} values asked of a ring of {}",
            self.buf.len()
        );
        let len = self.buf.len();
        // Index of back(n − 1), the first value returned; for n = 0 nothing is read.
        let mut idx = if n == 0 {
            0
        } else if self.head + 1 >= n {
            self.head + 1 - n
        } else {
            self.head + 1 + len - n
        };
        (0..n).map(move |_| {
            let v = self.buf[idx];
            idx = if idx + 1 == len { 0 } else { idx + 1 };
            v
        })
    }

    /// Sets every value to `value` (as a new ring would be).
    pub fn fill(&mut self, value: T) {
        self.buf.fill(value);
    }

    /// `i` wrapped into 0..len for 0 ≤ i ≤ len.
    fn wrap_forward(&self, i: usize) -> usize {
        if i >= self.buf.len() {
            0
        } else {
            i
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn starts_full_of_the_fill_value_and_drops_the_oldest() {
        let mut r = Ring::new(3, 0);
        assert_eq!((r.newest(), r.oldest(), r.capacity()), (0, 0, 3));
        for v in 1..=4 {
            r.push(v);
        }
        assert_eq!([r.back(0), r.back(1), r.back(2)], [4, 3, 2]);
        assert_eq!((r.newest(), r.oldest()), (4, 2));
        assert_eq!(r.recent(2).collect::<Vec<_>>(), vec![3, 4]);
        r.fill(7);
        assert_eq!(r.recent(3).collect::<Vec<_>>(), vec![7, 7, 7]);
    }

    #[test]
    fn a_ring_of_one_holds_the_last_push() {
        let mut r = Ring::new(1, 'a');
        r.push('b');
        assert_eq!((r.newest(), r.oldest(), r.back(0)), ('b', 'b', 'b'));
        assert_eq!(r.recent(0).count(), 0);
    }

    #[test]
    #[should_panic]
    fn reading_past_the_capacity_panics() {
        Ring::new(2, 0.0).back(2);
    }

    proptest! {
        /// Against the obvious model: a vector of everything pushed, after the fill values.
        #[test]
        fn behaves_like_the_tail_of_everything_pushed(
            capacity in 1usize..9,
            pushes in proptest::collection::vec(any::<i32>(), 0..40),
        ) {
            let mut ring = Ring::new(capacity, -1);
            let mut model = vec![-1; capacity];
            for &p in &pushes {
                ring.push(p);
                model.push(p);
                let tail = &model[model.len() - capacity..];
                prop_assert_eq!(ring.newest(), *tail.last().unwrap());
                prop_assert_eq!(ring.oldest(), tail[0]);
                for i in 0..capacity {
                    prop_assert_eq!(ring.back(i), tail[capacity - 1 - i]);
                }
                for n in 0..=capacity {
                    let recent: Vec<i32> = ring.recent(n).collect();
                    prop_assert_eq!(&recent[..], &tail[capacity - n..]);
                }
            }
        }
    }
}
