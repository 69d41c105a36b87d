//! Which faces count at which frame.

/// Which faces count at which frame (e.g. not occluded by another feather).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FaceMask {
    frames: usize,
    faces: usize,
    bits: Vec<u64>,
}

impl FaceMask {
    /// A mask of `frames x faces` with every entry set to `counted`.
    #[must_use]
    pub fn new(frames: usize, faces: usize, counted: bool) -> Self {
        let words = (frames * faces).div_ceil(64);
        FaceMask {
            frames,
            faces,
            bits: vec![if counted { u64::MAX } else { 0 }; words],
        }
    }
    /// Whether face `f` counts at frame `k`.
    #[must_use]
    #[inline]
    pub fn get(&self, k: usize, f: usize) -> bool {
        let i = k * self.faces + f;
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }
    /// Sets whether face `f` counts at frame `k`.
    pub fn set(&mut self, k: usize, f: usize, counted: bool) {
        let i = k * self.faces + f;
        if counted {
            self.bits[i / 64] |= 1 << (i % 64);
        } else {
            self.bits[i / 64] &= !(1 << (i % 64));
        }
    }
    /// Number of frames.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// Number of faces.
    #[must_use]
    pub fn faces(&self) -> usize {
        self.faces
    }
}
