//! The compact (CSR) neighbour list that every physics pass reuses.

use crate::Domain;
use glam::DVec2;

/// Neighbours of every particle in compressed-sparse-row form: the
/// neighbours of `i` are `indices[offsets[i]..offsets[i + 1]]`, sorted
/// ascending, never containing `i` itself. Separations are not stored (they
/// would cost 16 bytes a pair); [`NeighborList::pairs`] recomputes them by
/// minimum image, which is cheaper than reading them back from memory.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NeighborList {
    pub(crate) offsets: Vec<u32>,
    pub(crate) indices: Vec<u32>,
}

impl NeighborList {
    /// Number of particles the list was built for.
    #[inline]
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Whether the list holds no particles.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The neighbours of particle `i`, ascending.
    #[inline(always)]
    pub fn neighbors(&self, i: usize) -> &[u32] {
        let a = self.offsets[i] as usize;
        let b = self.offsets[i + 1] as usize;
        &self.indices[a..b]
    }

    /// Total number of (ordered) pairs, i.e. the sum of all row lengths.
    pub fn total_pairs(&self) -> usize {
        self.indices.len()
    }

    /// Mean number of neighbours per particle (0 for an empty list).
    pub fn mean_neighbors(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.indices.len() as f64 / self.len() as f64
        }
    }

    /// The row offsets (length `len() + 1`).
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// All neighbour indices, row after row.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// The neighbours of `i` with their minimum-image separation vectors
    /// `r_ij = x_i − x_j`.
    #[inline]
    pub fn pairs<'a>(
        &'a self,
        i: usize,
        positions: &'a [DVec2],
        domain: &'a Domain,
    ) -> impl Iterator<Item = (usize, DVec2)> + 'a {
        let xi = positions[i];
        self.neighbors(i).iter().map(move |&j| {
            let j = j as usize;
            (j, domain.min_image(xi - positions[j]))
        })
    }

    /// Splits a list built over two point sets laid end to end (the first
    /// `n_first` points, then the rest) into three lists, reusing their
    /// buffers: `aa`, the first set's rows restricted to the first set;
    /// `ab`, the first set's rows restricted to the second set (indices
    /// counted from `n_first`); `ba`, the second set's rows restricted to the
    /// first set. Rows stay sorted, so sums over the parts are identical
    /// whichever strategy built the whole. Pairs within the second set are
    /// dropped.
    pub fn split_into(
        &self,
        n_first: usize,
        aa: &mut NeighborList,
        ab: &mut NeighborList,
        ba: &mut NeighborList,
    ) {
        let nf = n_first as u32;
        for l in [&mut *aa, &mut *ab, &mut *ba] {
            l.offsets.clear();
            l.indices.clear();
            l.offsets.push(0);
        }
        for i in 0..self.len() {
            let row = self.neighbors(i);
            // Rows are sorted: the first set's indices come first.
            let k = row.partition_point(|&j| j < nf);
            if i < n_first {
                aa.indices.extend_from_slice(&row[..k]);
                aa.offsets.push(aa.indices.len() as u32);
                ab.indices.extend(row[k..].iter().map(|&j| j - nf));
                ab.offsets.push(ab.indices.len() as u32);
            } else {
                ba.indices.extend_from_slice(&row[..k]);
                ba.offsets.push(ba.indices.len() as u32);
            }
        }
    }

    /// Bytes held by the list's buffers (capacity, not length).
    pub fn memory_bytes(&self) -> usize {
        (self.offsets.capacity() + self.indices.capacity()) * std::mem::size_of::<u32>()
    }
}
