//! A point cache's frames in its file (`.pc2` or `.mdd`, opened by
//! [`crate::pc2::open`] or [`crate::mdd::open`]): either loaded whole into an
//! [`AnimatedMesh`] ([`CacheFile::load`]), or read one frame at a time as the
//! solver asks for them ([`CacheFile`] is a [`FrameSource`]), so that a
//! cache larger than memory can be analysed. 200,000 points x 1,000 frames
//! are 2.4 GB of `f32` in the file and would be 4.8 GB as positions in
//! memory; read frame by frame, the solver holds one block of frames.

use std::borrow::Cow;
use std::cell::RefCell;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use glam::DVec3;
use wingbeat_core::{AnimatedMesh, AxisMap, FrameSource, Timing, Topology};

use crate::error::FormatError;

/// An open point cache: where its frames are in the file and how its points
/// become positions (m, wingbeat's axes).
#[derive(Debug)]
pub struct CacheFile {
    path: PathBuf,
    /// Read only at given offsets ([`read_exact_at`]), so that threads
    /// share it without a lock.
    file: File,
    /// The byte where the first frame read starts.
    start: u64,
    points: usize,
    frames: usize,
    /// One coordinate from its four bytes (the file's byte order).
    float: fn([u8; 4]) -> f32,
    /// Metres per file unit.
    scale: f64,
    axes: AxisMap,
    /// The frame that could not be read, and why.
    failure: FrameFailure,
}

/// The lowest-numbered frame that a reader of frames on demand (a
/// [`FrameSource`]) could not read, and why. A frame it cannot read is
/// given to the solver as NaN, which the solver refuses; the caller then
/// reports this instead. Frames are read in parallel, so the lowest number
/// is kept, not the first seen: the error is the one reading the frames in
/// order would meet.
#[derive(Debug, Default)]
pub(crate) struct FrameFailure(Mutex<Option<(usize, FormatError)>>);

impl FrameFailure {
    /// Keeps `error`, met reading frame `k`, unless a lower frame failed.
    pub(crate) fn keep(&self, k: usize, error: FormatError) {
        let mut f = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if f.as_ref().is_none_or(|(at, _)| k < *at) {
            *f = Some((k, error));
        }
    }

    /// The failure kept, taken.
    pub(crate) fn take(&self) -> Option<FormatError> {
        let mut f = self.0.lock().unwrap_or_else(|e| e.into_inner());
        f.take().map(|(_, e)| e)
    }
}

/// `n` bytes of `file` from byte `at`.
pub(crate) fn read_at(file: &File, at: u64, n: usize) -> std::io::Result<Vec<u8>> {
    let mut b = vec![0u8; n];
    read_exact_at(file, &mut b, at)?;
    Ok(b)
}

/// Fills `buf` from byte `at` of `file`. The read names its offset instead
/// of moving the file's shared cursor, so several threads can read one
/// file at once.
fn read_exact_at(file: &File, buf: &mut [u8], at: u64) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileExt;
        file.read_exact_at(buf, at)
    }
    #[cfg(windows)]
    {
        use std::os::windows::fs::FileExt;
        let mut done = 0;
        while done < buf.len() {
            match file.seek_read(&mut buf[done..], at + done as u64)? {
                0 => return Err(std::io::ErrorKind::UnexpectedEof.into()),
                n => done += n,
            }
        }
        Ok(())
    }
}

thread_local! {
    /// The bytes of the last frame this thread read, kept so that the next
    /// frame's read does not allocate.
    static FRAME_BYTES: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

impl CacheFile {
    /// A cache whose `frames` frames of `points` points (`f32` x, y, z each,
    /// read by `float`) start at byte `start` of `file`; positions are
    /// `axes.apply(p * scale)`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        path: &Path,
        file: File,
        start: u64,
        points: usize,
        frames: usize,
        float: fn([u8; 4]) -> f32,
        scale: f64,
        axes: AxisMap,
    ) -> Self {
        CacheFile {
            path: path.to_path_buf(),
            file,
            start,
            points,
            frames,
            float,
            scale,
            axes,
            failure: FrameFailure::default(),
        }
    }

    /// Bytes that every frame's positions would take in memory (24 per
    /// point and frame).
    #[must_use]
    pub fn held_bytes(&self) -> u128 {
        self.points as u128 * self.frames as u128 * 24
    }

    /// Every frame in memory, with `topology` and `timing`. Refused before
    /// reading when the positions would not fit in the memory available;
    /// a non-finite coordinate is an error naming its sample and point.
    pub fn load(&self, topology: Topology, timing: Timing) -> Result<AnimatedMesh, FormatError> {
        crate::memory::positions_fit(self.points, self.frames)
            .map_err(|e| FormatError::content(&self.path, e))?;
        let bytes = read_at(&self.file, self.start, 12 * self.points * self.frames)
            .map_err(|e| FormatError::io(&self.path, e))?;
        let positions = crate::pc2::decode(&bytes, self.points, &self.path, self.float, |p| {
            self.place(p)
        })?;
        drop(bytes);
        AnimatedMesh::from_flat(topology, positions, self.frames, timing)
            .map_err(|e| FormatError::core(&self.path, e))
    }

    /// The lowest-numbered frame that [`FrameSource::frame`] could not
    /// read (its positions were given as NaN, which the solver refuses),
    /// taken: check this before reporting the solver's error.
    pub fn take_failure(&self) -> Option<FormatError> {
        self.failure.take()
    }

    /// A point in the file's units and axes as a position (m, wingbeat's
    /// axes).
    fn place(&self, p: DVec3) -> DVec3 {
        self.axes.apply(p * self.scale)
    }

    /// Frame `k`'s positions into `out`, or NaN with the failure kept.
    fn read_frame(&self, k: usize, out: &mut Vec<DVec3>) {
        out.clear();
        let frame_bytes = 12 * self.points;
        let at = self.start + (frame_bytes as u64) * k as u64;
        let read = FRAME_BYTES.with_borrow_mut(|bytes| {
            bytes.resize(frame_bytes, 0);
            read_exact_at(&self.file, bytes, at)?;
            out.extend(
                bytes
                    .chunks_exact(12)
                    .map(|b| self.place(crate::pc2::point(b, self.float))),
            );
            Ok::<(), std::io::Error>(())
        });
        if let Err(e) = read {
            let message = format!("reading frame {k} (byte {at}): {e}");
            self.failure
                .keep(k, FormatError::content(&self.path, message));
            out.resize(self.points, DVec3::NAN);
        }
    }
}

impl FrameSource for CacheFile {
    fn frame_count(&self) -> usize {
        self.frames
    }

    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        let mut out = Vec::with_capacity(self.points);
        self.read_frame(k, &mut out);
        Cow::Owned(out)
    }

    fn frame_into(&self, k: usize, out: &mut Vec<DVec3>) -> bool {
        self.read_frame(k, out);
        true
    }
}
