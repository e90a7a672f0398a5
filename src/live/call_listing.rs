//! The calls of a recording as the reference call log writes them
//! (`replay --log`): one line per call, the format of
//! `fixtures/ray1/ray1.log` (`load I R G B`, `activate`, `row Y`), and
//! lines of the same style for the calls that file lacks (see
//! [`Call::line`]).
//!
//! The listing is read as it is printed, one record at a time: every
//! line is [`Call::line`] of the call the record is, so a recording of a
//! run and [`CallLog`](crate::ray::CallLog) of the same run give the
//! same lines.

use std::io::BufRead;

use crate::live::record::{Event, RecordError, RecordReader};
use crate::ray::Call;

/// The call a record is (`None` for the cost and end records, which are
/// no calls).
pub fn call_of(event: &Event) -> Option<&Call> {
    match event {
        Event::Call(call) => Some(call),
        Event::Cost(_) | Event::Speed(_) | Event::Cut | Event::End(_) => None,
    }
}

/// Reads `reader` through and hands `emit` the listing in pieces of
/// whole lines, each piece about `chunk` bytes (the last one shorter):
/// the memory held does not grow with the recording. Stops at the first
/// error of `emit` or of the recording (a damaged record is reported
/// when it is reached, after the lines before it).
pub fn list_calls<R: BufRead, E: From<RecordError>>(
    reader: &mut RecordReader<R>,
    chunk: usize,
    mut emit: impl FnMut(&str) -> Result<(), E>,
) -> Result<(), E> {
    let mut text = String::with_capacity(chunk + 64);
    while let Some(event) = reader.next_event()? {
        if let Some(call) = call_of(&event) {
            text.push_str(&call.line());
            text.push('\n');
            if text.len() >= chunk {
                emit(&text)?;
                text.clear();
            }
        }
    }
    if !text.is_empty() {
        emit(&text)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::record::tests::sample;
    use std::path::Path;

    #[test]
    fn every_call_has_its_line_and_pieces_are_whole_lines() {
        let bytes = sample().to_bytes();
        let want = "setmode 257\nblackpalette\nactivate\nload 1 10 10 -1\nrow 0\n\
                    beep\nwaitkey\nshowpalette\nwaitkey\nclose\n";
        for chunk in [1, 7, 1 << 16] {
            let mut reader = RecordReader::new(&bytes[..], Path::new("r")).unwrap();
            let mut pieces = Vec::new();
            list_calls::<_, RecordError>(&mut reader, chunk, |t| {
                pieces.push(t.to_string());
                Ok(())
            })
            .unwrap();
            assert!(pieces.iter().all(|p| p.ends_with('\n')));
            assert_eq!(pieces.concat(), want, "{chunk}");
        }
        assert_eq!(Call::LoadBwPalette.line(), "bwpalette");
    }
}
