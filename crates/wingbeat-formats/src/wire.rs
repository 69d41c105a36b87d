//! Results handed between processes as bytes: the command line reads the
//! files whose third-party readers can end a process (USD stages, C3D
//! files) in a process of its own. Little-endian throughout; floating-point
//! values are their own bits, so what comes back is what was read.

use glam::DVec3;
use wingbeat_mocap::MarkerSet;

/// Appends values to a byte buffer.
#[derive(Default)]
pub(crate) struct Writer(Vec<u8>);

impl Writer {
    pub(crate) fn byte(&mut self, b: u8) {
        self.0.push(b);
    }
    pub(crate) fn into_bytes(self) -> Vec<u8> {
        self.0
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn bool(&mut self, v: bool) {
        self.0.push(u8::from(v));
    }
    pub(crate) fn str(&mut self, s: &str) {
        self.len(s.len());
        self.0.extend_from_slice(s.as_bytes());
    }
    pub(crate) fn strs(&mut self, v: &[String]) {
        self.len(v.len());
        v.iter().for_each(|s| self.str(s));
    }
    pub(crate) fn opt_f64(&mut self, v: Option<f64>) {
        self.bool(v.is_some());
        self.f64(v.unwrap_or(0.0));
    }
}

/// Takes values from a byte buffer; `None` when it runs out or a value is
/// not one that [`Writer`] writes.
pub(crate) struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Reader(bytes)
    }
    /// Bytes not yet taken.
    pub(crate) fn left(&self) -> usize {
        self.0.len()
    }
    pub(crate) fn bytes(&mut self, n: usize) -> Option<&'a [u8]> {
        if n > self.0.len() {
            return None;
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Some(a)
    }
    pub(crate) fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.bytes(8)?.try_into().ok()?))
    }
    /// A count of items of at least `size` bytes each, no more than the
    /// bytes left could hold.
    pub(crate) fn len(&mut self, size: usize) -> Option<usize> {
        let n = usize::try_from(self.u64()?).ok()?;
        (n.checked_mul(size.max(1))? <= self.0.len()).then_some(n)
    }
    pub(crate) fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.bytes(8)?.try_into().ok()?))
    }
    pub(crate) fn bool(&mut self) -> Option<bool> {
        match self.bytes(1)?[0] {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }
    pub(crate) fn str(&mut self) -> Option<String> {
        let n = self.len(1)?;
        String::from_utf8(self.bytes(n)?.to_vec()).ok()
    }
    pub(crate) fn strs(&mut self) -> Option<Vec<String>> {
        let n = self.len(8)?;
        (0..n).map(|_| self.str()).collect()
    }
    pub(crate) fn opt_f64(&mut self) -> Option<Option<f64>> {
        let some = self.bool()?;
        let v = self.f64()?;
        Some(some.then_some(v))
    }
    pub(crate) fn u32s(&mut self) -> Option<Vec<u32>> {
        let n = self.len(4)?;
        let b = self.bytes(4 * n)?;
        Some(
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        )
    }
    pub(crate) fn done(&self) -> Option<()> {
        self.0.is_empty().then_some(())
    }
}

pub(crate) fn u32s(w: &mut Writer, v: &[u32]) {
    w.len(v.len());
    for x in v {
        w.0.extend_from_slice(&x.to_le_bytes());
    }
}

/// A marker set as bytes.
#[must_use]
pub fn encode_marker_set(set: &MarkerSet) -> Vec<u8> {
    let mut w = Writer::default();
    w.strs(&set.names);
    w.f64(set.dt);
    w.len(set.data.len());
    for p in &set.data {
        w.f64(p.x);
        w.f64(p.y);
        w.f64(p.z);
    }
    w.into_bytes()
}

/// The marker set [`encode_marker_set`] wrote, or `None` for other bytes.
#[must_use]
pub fn decode_marker_set(bytes: &[u8]) -> Option<MarkerSet> {
    let mut r = Reader::new(bytes);
    let names = r.strs()?;
    let dt = r.f64()?;
    let n = r.len(24)?;
    let data = (0..n)
        .map(|_| Some(DVec3::new(r.f64()?, r.f64()?, r.f64()?)))
        .collect::<Option<Vec<_>>>()?;
    r.done()?;
    MarkerSet::new(names, dt, data).ok()
}
