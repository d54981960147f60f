//! Bounded reads of the files a user gives (study files, speed traces, tables of points,
//! motions, references): read to the end, or to one byte past a limit, so that an endless
//! device or a wrong file is refused at the limit rather than read until memory runs out.

use std::io::Read;

/// The bytes of `reader` to its end, or `None` when it holds more than `limit` bytes (it is
/// read no further than one byte past the limit).
///
/// ```
/// use slosh_runner::input::read_bounded;
/// assert_eq!(read_bounded(&b"abc"[..], 3).unwrap(), Some(b"abc".to_vec()));
/// assert_eq!(read_bounded(&b"abcd"[..], 3).unwrap(), None);
/// ```
pub fn read_bounded(reader: impl Read, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    let mut bytes = Vec::new();
    reader.take(limit + 1).read_to_end(&mut bytes)?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}
