//! Sparsity pattern of a symmetric block-3×3 matrix, in compressed sparse row form.

/// The pattern is built once from the connectivity of a model (the pairs of points that interact) and
/// then shared by every matrix assembled on it. Each block row's columns are sorted and unique, and the
/// diagonal block is always present, so `slot(i, i)` never fails.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BlockPattern {
    row_start: Vec<usize>,
    column: Vec<usize>,
    diagonal_slot: Vec<usize>,
}

impl BlockPattern {
    /// Pattern of an `n × n` block matrix coupling each pair `(i, j)` both ways, plus every diagonal block.
    /// Pairs with an index `>= n` are a caller bug and panic in debug builds; duplicate pairs are merged.
    pub fn from_pairs(n: usize, pairs: impl IntoIterator<Item = (usize, usize)>) -> Self {
        let mut neighbours: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for (i, j) in pairs {
            debug_assert!(i < n && j < n, "pair ({i}, {j}) out of range for {n} rows");
            if i != j {
                neighbours[i].push(j);
                neighbours[j].push(i);
            }
        }
        let mut row_start = Vec::with_capacity(n + 1);
        let mut column = Vec::new();
        let mut diagonal_slot = Vec::with_capacity(n);
        row_start.push(0);
        for (i, row) in neighbours.iter_mut().enumerate() {
            row.sort_unstable();
            row.dedup();
            let base = column.len();
            let diag = row.binary_search(&i).expect("diagonal present by construction");
            diagonal_slot.push(base + diag);
            column.extend_from_slice(row);
            row_start.push(column.len());
        }
        Self { row_start, column, diagonal_slot }
    }

    /// Number of block rows (and columns).
    pub fn row_count(&self) -> usize {
        self.diagonal_slot.len()
    }

    /// Number of stored blocks.
    pub fn block_count(&self) -> usize {
        self.column.len()
    }

    /// Index into the value array of block `(i, j)`, or `None` when the pattern does not hold it.
    /// Binary search: call it once at set-up, store the slot, and assemble by slot afterwards.
    pub fn slot(&self, i: usize, j: usize) -> Option<usize> {
        let start = *self.row_start.get(i)?;
        let end = self.row_start[i + 1];
        self.column[start..end].binary_search(&j).ok().map(|k| start + k)
    }

    /// Slot of the diagonal block of row `i`.
    pub fn diagonal_slot(&self, i: usize) -> usize {
        self.diagonal_slot[i]
    }

    /// Slots `start..end` of block row `i`.
    pub fn row_slots(&self, i: usize) -> std::ops::Range<usize> {
        self.row_start[i]..self.row_start[i + 1]
    }

    /// Block column of a slot.
    pub fn column_of(&self, slot: usize) -> usize {
        self.column[slot]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_is_symmetric_sorted_and_holds_the_diagonal() {
        let p = BlockPattern::from_pairs(4, [(0, 2), (2, 0), (3, 1), (1, 1)]);
        assert_eq!(p.row_count(), 4);
        assert_eq!(p.block_count(), 4 + 4);
        for i in 0..4 {
            assert_eq!(p.slot(i, i), Some(p.diagonal_slot(i)));
            let cols: Vec<_> = p.row_slots(i).map(|s| p.column_of(s)).collect();
            assert!(cols.windows(2).all(|w| w[0] < w[1]));
        }
        assert!(p.slot(0, 2).is_some() && p.slot(2, 0).is_some());
        assert!(p.slot(1, 3).is_some() && p.slot(3, 1).is_some());
        assert_eq!(p.slot(0, 1), None);
        assert_eq!(p.slot(9, 0), None);
    }
}
