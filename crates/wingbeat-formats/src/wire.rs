//! Results handed between processes as bytes: the command line reads the
//! files whose third-party readers can end a process (USD stages, C3D
//! files) in a process of its own. Little-endian throughout; floating-point
//! values are their own bits, so what comes back is what was read.

use glam::DVec3;
use wingbeat_mocap::MarkerSet;

/// Appends values to a byte buffer.
#[derive(Default)]
pub(crate) struct Writer(Vec<u8>);

// Some primitives serve only the USD mesh's encoding.
#[cfg_attr(not(feature = "usd"), allow(dead_code))]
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
    /// A count, then the values.
    pub(crate) fn u32s(&mut self, v: &[u32]) {
        self.len(v.len());
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    /// The points' coordinates (no count: the reader knows how many).
    pub(crate) fn points(&mut self, points: &[DVec3]) {
        for p in points {
            self.f64(p.x);
            self.f64(p.y);
            self.f64(p.z);
        }
    }
}

/// Takes values from a byte buffer; `None` when it runs out or a value is
/// not one that [`Writer`] writes.
pub(crate) struct Reader<'a>(&'a [u8]);

// Some primitives serve only the USD mesh's encoding.
#[cfg_attr(not(feature = "usd"), allow(dead_code))]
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
    /// `n` points that [`Writer::points`] wrote.
    pub(crate) fn points(&mut self, n: usize) -> Option<Vec<DVec3>> {
        let b = self.bytes(n.checked_mul(24)?)?;
        let f = |c: &[u8]| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
        Some(
            b.chunks_exact(24)
                .map(|c| DVec3::new(f(&c[..8]), f(&c[8..16]), f(&c[16..])))
                .collect(),
        )
    }
    pub(crate) fn done(&self) -> Option<()> {
        self.0.is_empty().then_some(())
    }
}

/// A marker set as bytes.
#[must_use]
pub fn encode_marker_set(set: &MarkerSet) -> Vec<u8> {
    let mut w = Writer::default();
    w.strs(&set.names);
    w.f64(set.dt);
    w.len(set.data.len());
    w.points(&set.data);
    w.into_bytes()
}

/// The marker set [`encode_marker_set`] wrote, or `None` for other bytes.
#[must_use]
pub fn decode_marker_set(bytes: &[u8]) -> Option<MarkerSet> {
    let mut r = Reader::new(bytes);
    let names = r.strs()?;
    let dt = r.f64()?;
    let n = r.len(24)?;
    let data = r.points(n)?;
    r.done()?;
    MarkerSet::new(names, dt, data).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_marker_set_comes_back_to_the_bit_and_a_damaged_one_is_refused() {
        let data = vec![
            DVec3::new(0.1, -2.5e-3, 7.0),
            DVec3::NAN,
            DVec3::new(1e300, -0.0, 3.0),
            DVec3::new(4.0, 5.0, 6.0),
        ];
        let set = MarkerSet::new(vec!["wrist".into(), "tip".into()], 0.004, data).unwrap();
        let bytes = encode_marker_set(&set);
        let back = decode_marker_set(&bytes).unwrap();
        assert_eq!(back.names, set.names);
        assert_eq!(back.dt.to_bits(), set.dt.to_bits());
        let bits = |s: &MarkerSet| -> Vec<[u64; 3]> {
            s.data
                .iter()
                .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect()
        };
        assert_eq!(bits(&back), bits(&set));
        for n in 0..bytes.len() {
            assert!(decode_marker_set(&bytes[..n]).is_none(), "{n} bytes");
        }
        let mut longer = bytes;
        longer.push(0);
        assert!(decode_marker_set(&longer).is_none());
    }
}
