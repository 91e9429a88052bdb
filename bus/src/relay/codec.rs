//! The relay's byte form of the run's samples between two hosts.
//!
//! A relayed sample is `[tag: u32][count: u32][header][count items]`, each part the
//! exact bytes of the `#[repr(C)]` wire type of `crate::wire` (no padding in any of
//! them, asserted below; every bit pattern of their fields is a valid value). Both
//! hosts must lay the types out alike: the handshake compares [`fingerprint`]s. What
//! arrives is checked for length here and validated like any local sample by its
//! receivers (`wire.rs`): a relayed frame is not trusted more than a local one.

use crate::wire::{Control, FrameHeader, Globals, GoalsHeader, Lifecycle, MessagesHeader, VehicleState};
use cordon_core::frame::MSG_WORDS;
use core::mem::size_of;

/// Host 1 → host 2: a frame (`FrameHeader` + `VehicleState` slots).
pub const TAG_FRAME: u32 = 1;
/// Host 1 → host 2: globals (`Globals`, no items).
pub const TAG_GLOBALS: u32 = 2;
/// Host 1 → host 2: a goal set (`GoalsHeader` + `[f64; 2]` points).
pub const TAG_GOALS: u32 = 3;
/// Host 1 → host 2: the neighbour messages of a frame (`MessagesHeader` + messages).
pub const TAG_MESSAGES: u32 = 4;
/// Host 2 → host 1: controls of one or more remote agents (no header, `Control` items).
pub const TAG_CONTROLS: u32 = 5;
/// Host 2 → host 1: lifecycle announcements of remote agents (no header, `Lifecycle`).
pub const TAG_LIFECYCLE: u32 = 6;

/// A type whose bytes are all fields (no padding) and whose every bit pattern is valid.
///
/// # Safety
/// Implement only for `#[repr(C)]` types made of integers and floats without padding.
pub(crate) unsafe trait Plain: Copy + 'static {}

// SAFETY (all): `#[repr(C)]`, only u32 / u64 / f64 fields, sizes asserted below.
unsafe impl Plain for VehicleState {}
unsafe impl Plain for FrameHeader {}
unsafe impl Plain for Globals {}
unsafe impl Plain for Control {}
unsafe impl Plain for GoalsHeader {}
unsafe impl Plain for MessagesHeader {}
unsafe impl Plain for Lifecycle {}
unsafe impl Plain for [f64; 2] {}
unsafe impl Plain for [f64; MSG_WORDS] {}
/// The header of a sample without one.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub(crate) struct NoHeader;
// SAFETY: zero-sized.
unsafe impl Plain for NoHeader {}

const _: () = {
    assert!(size_of::<VehicleState>() == 40);
    assert!(size_of::<FrameHeader>() == 64);
    assert!(size_of::<Globals>() == 64);
    assert!(size_of::<Control>() == 56 + 8 * MSG_WORDS);
    assert!(size_of::<GoalsHeader>() == 8);
    assert!(size_of::<MessagesHeader>() == 16);
    assert!(size_of::<Lifecycle>() == 48);
};

/// What both hosts must agree on before relaying bytes: byte order, the relay's
/// version (2: the hello carries the joiner's Zenoh id and the run's token) and every
/// relayed type's size.
pub fn fingerprint() -> String {
    let endian = if cfg!(target_endian = "little") { "le" } else { "be" };
    format!(
        "cordon-relay-2 {endian} vs{} fh{} g{} c{} gh{} mh{} l{} m{MSG_WORDS}",
        size_of::<VehicleState>(),
        size_of::<FrameHeader>(),
        size_of::<Globals>(),
        size_of::<Control>(),
        size_of::<GoalsHeader>(),
        size_of::<MessagesHeader>(),
        size_of::<Lifecycle>(),
    )
}

fn bytes_of<T: Plain>(v: &[T]) -> &[u8] {
    // SAFETY: T is Plain: every byte of the slice is an initialised field.
    unsafe { core::slice::from_raw_parts(v.as_ptr().cast::<u8>(), core::mem::size_of_val(v)) }
}

/// Encodes one relayed sample.
pub(crate) fn encode<H: Plain, T: Plain>(tag: u32, header: &H, items: &[T]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + size_of::<H>() + core::mem::size_of_val(items));
    out.extend_from_slice(&tag.to_ne_bytes());
    out.extend_from_slice(&(items.len() as u32).to_ne_bytes());
    out.extend_from_slice(bytes_of(core::slice::from_ref(header)));
    out.extend_from_slice(bytes_of(items));
    out
}

/// The host 2 → host 1 bytes of these controls, as the away gateway relays them (the
/// tests' foreign Zenoh peer forges such samples too).
pub fn encode_controls(items: &[Control]) -> Vec<u8> {
    encode(TAG_CONTROLS, &NoHeader, items)
}

/// The host 2 → host 1 bytes of these lifecycle announcements.
pub fn encode_lifecycle(items: &[Lifecycle]) -> Vec<u8> {
    encode(TAG_LIFECYCLE, &NoHeader, items)
}

/// The tag and tick of relayed bytes, for the hop log (`hops.rs`): a frame's, globals'
/// or messages' tick, the highest tick of a batch of controls. None for goals, lifecycle
/// and anything malformed.
pub fn tag_and_tick(bytes: &[u8]) -> Option<(u32, u64)> {
    let d = Decoded::new(bytes).ok()?;
    let tick = match d.tag {
        TAG_FRAME => d.header::<FrameHeader>().tick,
        TAG_GLOBALS => d.header::<Globals>().tick,
        TAG_MESSAGES => d.header::<MessagesHeader>().tick,
        TAG_CONTROLS => (0..d.count).filter_map(|i| d.item::<NoHeader, Control>(i)).map(|c| c.tick).max()?,
        _ => return None,
    };
    Some((d.tag, tick))
}

/// Why relayed bytes are not a sample.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CodecError {
    /// Fewer than the 8 bytes of tag and count.
    #[error("relayed sample of {0} bytes: shorter than its 8-byte prefix")]
    Short(usize),
    /// An unknown tag.
    #[error("relayed sample with unknown tag {0}")]
    Tag(u32),
    /// The length does not match the tag's header and item count.
    #[error("relayed sample (tag {tag}): {len} bytes, {count} items need {need}")]
    Length {
        /// The tag.
        tag: u32,
        /// Bytes received.
        len: usize,
        /// Items announced.
        count: u32,
        /// Bytes those need.
        need: usize,
    },
}

/// A relayed sample, its length checked against its tag.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Decoded<'a> {
    pub(crate) tag: u32,
    pub(crate) count: usize,
    body: &'a [u8],
}

/// Header and item sizes of a tag.
fn sizes(tag: u32) -> Option<(usize, usize)> {
    Some(match tag {
        TAG_FRAME => (size_of::<FrameHeader>(), size_of::<VehicleState>()),
        TAG_GLOBALS => (size_of::<Globals>(), 0),
        TAG_GOALS => (size_of::<GoalsHeader>(), size_of::<[f64; 2]>()),
        TAG_MESSAGES => (size_of::<MessagesHeader>(), size_of::<[f64; MSG_WORDS]>()),
        TAG_CONTROLS => (0, size_of::<Control>()),
        TAG_LIFECYCLE => (0, size_of::<Lifecycle>()),
        _ => return None,
    })
}

impl<'a> Decoded<'a> {
    /// Checks the prefix and the length.
    pub(crate) fn new(b: &'a [u8]) -> Result<Self, CodecError> {
        if b.len() < 8 {
            return Err(CodecError::Short(b.len()));
        }
        let word = |i: usize| u32::from_ne_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        let (tag, count) = (word(0), word(4));
        let (h, item) = sizes(tag).ok_or(CodecError::Tag(tag))?;
        let need = (count as usize).checked_mul(item).and_then(|n| n.checked_add(8 + h));
        if need != Some(b.len()) || (item == 0 && count != 0) {
            return Err(CodecError::Length { tag, len: b.len(), count, need: need.unwrap_or(usize::MAX) });
        }
        Ok(Decoded { tag, count: count as usize, body: &b[8..] })
    }

    /// The header (`H` must be the tag's header type).
    pub(crate) fn header<H: Plain>(&self) -> H {
        debug_assert!(size_of::<H>() <= self.body.len());
        // SAFETY: `new` checked the body holds the tag's header; H is Plain.
        unsafe { core::ptr::read_unaligned(self.body.as_ptr().cast::<H>()) }
    }

    /// Item `i` (`T` the tag's item type, `H` its header type), or None past the end.
    pub(crate) fn item<H: Plain, T: Plain>(&self, i: usize) -> Option<T> {
        if i >= self.count {
            return None;
        }
        let at = size_of::<H>() + i * size_of::<T>();
        let end = at.checked_add(size_of::<T>())?;
        let s = self.body.get(at..end)?;
        // SAFETY: `s` holds exactly size_of::<T>() bytes; T is Plain.
        Some(unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<T>()) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_refusals() {
        let h = FrameHeader { tick: 7, t: 0.35, n_ugv: 2, n_uav: 1, ..Default::default() };
        let vs = [
            VehicleState { pos: [1.0, 2.0], vel: [3.0, -4.0], flags: 3, id: 0 },
            VehicleState { pos: [5.0, f64::NAN], vel: [0.0, 0.0], flags: 1, id: 1 },
        ];
        let b = encode(TAG_FRAME, &h, &vs);
        let d = Decoded::new(&b).unwrap();
        assert_eq!((d.tag, d.count), (TAG_FRAME, 2));
        assert_eq!(d.header::<FrameHeader>(), h);
        assert_eq!(d.item::<FrameHeader, VehicleState>(0), Some(vs[0]));
        assert!(d.item::<FrameHeader, VehicleState>(1).is_some_and(|v| v.pos[1].is_nan()));
        assert_eq!(d.item::<FrameHeader, VehicleState>(2), None);
        assert!(matches!(Decoded::new(&b[..b.len() - 1]), Err(CodecError::Length { .. })));
        assert!(matches!(Decoded::new(&b[..5]), Err(CodecError::Short(5))));
        let mut bad = b.clone();
        bad[0] = 99;
        assert!(matches!(Decoded::new(&bad), Err(CodecError::Tag(_))));
        let mut huge = b.clone();
        huge[4..8].copy_from_slice(&u32::MAX.to_ne_bytes());
        assert!(matches!(Decoded::new(&huge), Err(CodecError::Length { .. })));
        let c = [Control { tick: 3, id: 40, ..Default::default() }];
        let d2 = encode(TAG_CONTROLS, &NoHeader, &c);
        let d = Decoded::new(&d2).unwrap();
        assert_eq!(d.item::<NoHeader, Control>(0), Some(c[0]));
        let g = encode::<Globals, VehicleState>(TAG_GLOBALS, &Globals { tick: 9, ..Default::default() }, &[]);
        assert_eq!(Decoded::new(&g).unwrap().header::<Globals>().tick, 9);
        assert!(fingerprint().starts_with("cordon-relay-2"));
    }
}
