//! docs/protocol.md is the protocol an agent in another language implements: these tests
//! parse its layout tables (a `### `Name` — S bytes, alignment A` heading and the
//! `| offset | field | type | ... |` rows under it) and check them against the Rust types,
//! sizes, alignments, offsets (`std::mem::offset_of!`) and field types, so the document
//! cannot drift from the wire.

use std::collections::BTreeMap;

/// The protocol document (compiled in: editing it reruns the check).
pub(crate) const DOC: &str = include_str!("../../docs/protocol.md");

/// One documented type: size, alignment, fields `(offset, name, type)`.
#[derive(Debug)]
pub(crate) struct DocType {
    pub(crate) size: usize,
    pub(crate) align: usize,
    pub(crate) fields: Vec<(usize, String, String)>,
}

/// Every layout table of the document, by heading name.
pub(crate) fn tables() -> BTreeMap<String, DocType> {
    let mut out = BTreeMap::new();
    let mut lines = DOC.lines().peekable();
    while let Some(line) = lines.next() {
        let Some(rest) = line.strip_prefix("### ") else { continue };
        let Some((name, tail)) = rest.split_once(" — ") else { continue };
        let num = |after: &str| -> Option<usize> {
            let words: Vec<&str> = tail.split_whitespace().collect();
            let i = words.iter().position(|w| w.trim_end_matches(',') == after)?;
            if after == "bytes" { words.get(i.wrapping_sub(1)) } else { words.get(i + 1) }?
                .trim_end_matches(',')
                .parse()
                .ok()
        };
        let (Some(size), Some(align)) = (num("bytes"), num("alignment")) else { continue };
        let mut fields = Vec::new();
        while let Some(l) = lines.peek() {
            let l = l.trim();
            if l.is_empty() && !fields.is_empty() {
                break;
            }
            lines.next();
            if !l.starts_with('|') {
                continue;
            }
            let cells: Vec<String> = l.split('|').map(|c| c.trim().trim_matches('`').to_string()).collect();
            if let (Some(Ok(off)), Some(f), Some(t)) =
                (cells.get(1).map(|c| c.parse::<usize>()), cells.get(2), cells.get(3))
            {
                fields.push((off, f.clone(), t.clone()));
            }
        }
        out.insert(name.trim_matches('`').to_string(), DocType { size, align, fields });
    }
    out
}

/// Size of a documented field type: `u32`, `u64`, `f64`, `[T; N]`.
pub(crate) fn type_size(t: &str) -> Option<usize> {
    match t {
        "u32" => Some(4),
        "u64" | "f64" => Some(8),
        _ => {
            let inner = t.strip_prefix('[')?.strip_suffix(']')?;
            let (elem, n) = inner.rsplit_once(';')?;
            Some(type_size(elem.trim())? * n.trim().parse::<usize>().ok()?)
        }
    }
}

/// Checks one documented type against `(size, align, [(name, offset, size)])` of Rust.
pub(crate) fn check(name: &str, size: usize, align: usize, rust: &[(&str, usize, usize)]) {
    let t = tables();
    let d = t.get(name).unwrap_or_else(|| panic!("docs/protocol.md has no layout table for {name}"));
    assert_eq!((d.size, d.align), (size, align), "{name}: documented size / alignment");
    let doc: Vec<&str> = d.fields.iter().map(|f| f.1.as_str()).collect();
    let ours: Vec<&str> = rust.iter().map(|f| f.0).collect();
    assert_eq!(doc, ours, "{name}: documented fields");
    for ((off, f, ty), (_, roff, rsize)) in d.fields.iter().zip(rust) {
        assert_eq!(*off, *roff, "{name}.{f}: documented offset");
        assert_eq!(type_size(ty), Some(*rsize), "{name}.{f}: documented type {ty} is not {rsize} bytes");
    }
}

/// `(name, offset, size)` of each field of a struct, in declaration order.
macro_rules! layout_of {
    ($t:ty { $($f:ident),* $(,)? }) => {{
        fn size<T, F>(_: fn(&T) -> &F) -> usize {
            core::mem::size_of::<F>()
        }
        vec![$((stringify!($f), core::mem::offset_of!($t, $f), size(|v: &$t| &v.$f))),*]
    }};
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::*;
    use core::mem::{align_of, size_of};

    macro_rules! doc_equals_rust {
        ($t:ident { $($f:ident),* $(,)? }) => {
            check(stringify!($t), size_of::<$t>(), align_of::<$t>(), &layout_of!($t { $($f),* }))
        };
    }

    #[test]
    fn every_documented_payload_is_the_rust_type() {
        doc_equals_rust!(VehicleState { pos, vel, flags, id });
        doc_equals_rust!(FrameHeader { tick, t, origin, cell, n_ugv, n_uav, phase, column, stop, _pad });
        doc_equals_rust!(Globals {
            tick,
            gamma,
            log_beta,
            phi_g,
            gamma_a,
            log_beta_a,
            phase,
            column,
            goal_generation,
            dropped
        });
        doc_equals_rust!(Control { tick, id, dropped, value, msg, phase, column, heard, central, state, pid });
        doc_equals_rust!(GoalsHeader { generation, n });
        doc_equals_rust!(MessagesHeader { tick, n, _pad });
        doc_equals_rust!(Lifecycle { id, kind, pid, state, publishers });
        doc_equals_rust!(Roster { frame, globals, goals, messages });
        doc_equals_rust!(AuctionMsg { generation, round, agent, kind, object, _pad, amount, digest, bids });
    }

    #[test]
    fn a_drifted_table_is_caught() {
        // the checker itself: a wrong offset, a wrong type, a missing field all fail
        let rust = layout_of!(GoalsHeader { generation, n });
        let wrong_offset = [("generation", 0, 4), ("n", 8, 4)];
        let wrong_size = [("generation", 0, 4), ("n", 4, 8)];
        for bad in [&wrong_offset[..], &wrong_size[..], &rust[..1]] {
            let r = std::panic::catch_unwind(|| check("GoalsHeader", 8, 4, bad));
            assert!(r.is_err(), "{bad:?} passed");
        }
        assert_eq!(type_size("[[u64; 2]; 2]"), Some(32));
        assert_eq!(type_size("[f64; 8]"), Some(64));
        assert_eq!(type_size("i32"), None);
    }

    #[test]
    fn the_documented_type_names_are_the_ones_iceoryx2_checks() {
        use iceoryx2::prelude::ZeroCopySend;
        // SAFETY: type_name only returns a &'static str.
        let names = unsafe {
            [
                ("VehicleState", <VehicleState as ZeroCopySend>::type_name()),
                ("FrameHeader", <FrameHeader as ZeroCopySend>::type_name()),
                ("Globals", <Globals as ZeroCopySend>::type_name()),
                ("Control", <Control as ZeroCopySend>::type_name()),
                ("GoalsHeader", <GoalsHeader as ZeroCopySend>::type_name()),
                ("MessagesHeader", <MessagesHeader as ZeroCopySend>::type_name()),
                ("Lifecycle", <Lifecycle as ZeroCopySend>::type_name()),
                ("Roster", <Roster as ZeroCopySend>::type_name()),
                ("AuctionMsg", <AuctionMsg as ZeroCopySend>::type_name()),
                ("goal point", <[f64; 2] as ZeroCopySend>::type_name()),
                ("message", <[f64; 8] as ZeroCopySend>::type_name()),
                ("no user header", <() as ZeroCopySend>::type_name()),
            ]
        };
        for (what, name) in names {
            let row =
                DOC.lines().find(|l| l.starts_with(&format!("| `{what}` |")) || l.starts_with(&format!("| {what} |")));
            let row = row.unwrap_or_else(|| panic!("docs/protocol.md: no type-name row for {what}"));
            assert!(row.contains(&format!("`{name}`")), "{what}: iceoryx2 checks {name:?}, the document says {row}");
        }
    }
}
