//! Small helpers shared by the conversions: vectors of strings and scalars in and out of a buffer.

use flatbuffers::{Allocator, FlatBufferBuilder, ForwardsUOffset, Vector, WIPOffset};

/// A vector of strings under construction.
pub(crate) type StrVec<'b> = WIPOffset<Vector<'b, ForwardsUOffset<&'b str>>>;

/// Writes a vector of strings.
pub(crate) fn strings<'b, A: Allocator + 'b>(
    fbb: &mut FlatBufferBuilder<'b, A>,
    items: &[String],
) -> StrVec<'b> {
    let offsets: Vec<_> = items.iter().map(|s| fbb.create_string(s)).collect();
    fbb.create_vector(&offsets)
}

/// Reads an optional vector of strings (absent reads as empty).
pub(crate) fn read_strings(v: Option<Vector<'_, ForwardsUOffset<&str>>>) -> Vec<String> {
    v.map(|v| v.iter().map(str::to_owned).collect())
        .unwrap_or_default()
}

/// Reads an optional string (absent reads as empty).
pub(crate) fn read_str(s: Option<&str>) -> String {
    s.map(str::to_owned).unwrap_or_default()
}

/// Reads an optional vector of f64 (absent reads as empty).
pub(crate) fn read_f64s(v: Option<Vector<'_, f64>>) -> Vec<f64> {
    v.map(|v| v.iter().collect()).unwrap_or_default()
}

/// Writes each item with `f` and collects the offsets into a vector of tables.
pub(crate) fn tables<'b, A: Allocator + 'b, T, R>(
    fbb: &mut FlatBufferBuilder<'b, A>,
    items: &[T],
    mut f: impl FnMut(&T, &mut FlatBufferBuilder<'b, A>) -> WIPOffset<R>,
) -> WIPOffset<Vector<'b, ForwardsUOffset<R>>> {
    let offsets: Vec<_> = items.iter().map(|item| f(item, fbb)).collect();
    fbb.create_vector(&offsets)
}

/// Reads an optional vector of tables with a fallible conversion (absent reads as empty).
pub(crate) fn read_tables<'a, R: flatbuffers::Follow<'a> + 'a, T, E>(
    v: Option<Vector<'a, ForwardsUOffset<R>>>,
    f: impl FnMut(R::Inner) -> Result<T, E>,
) -> Result<Vec<T>, E> {
    match v {
        Some(v) => v.iter().map(f).collect(),
        None => Ok(Vec::new()),
    }
}

/// The `Message` constants and version accessor for one generated root type.
macro_rules! message_meta {
    ($root:ident, $topic:literal, $file:literal) => {
        type Root<'a> = crate::fb::vlm_tamp::$root<'a>;
        const NAME: &'static str = concat!("vlm_tamp.", stringify!($root));
        const TOPIC: &'static str = $topic;
        const BFBS: &'static [u8] =
            include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/bfbs/", $file));
        const BFBS_FILE: &'static str = $file;
        fn root_version(root: &Self::Root<'_>) -> u32 {
            root.version()
        }
    };
}
pub(crate) use message_meta;
