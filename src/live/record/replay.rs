//! Playing a recording back on a `RayScreen`.

use super::*;

/// What a recording says beside RAY's calls, handed to the replay's
/// `on_aside` as it comes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aside<'a> {
    /// The cost of the next row.
    Cost(&'a Work),
    /// The speed the run was shown at from here on.
    Speed(Speed),
}

/// Plays a recording on `screen` as it is read, record by record: the
/// same calls RAY made, so the card ends in the same state. Each cost
/// record is handed to `on_cost` before the row it belongs to, and each
/// speed change when it comes; a recording cut short ends with `None`
/// ([`RecordReader::cut_short`] says so); `stop` is
/// asked before each record (true: stop there). A run of palette
/// activations with nothing between them is made once: the later ones
/// load the DAC with the palette it already holds. Returns `Colors used`
/// (`None` when stopped); a record that is wrong is an error when it is
/// reached, before it is played.
pub fn replay<R: BufRead, S: RayScreen>(
    reader: &mut RecordReader<R>,
    screen: &mut S,
    mut on_cost: impl FnMut(&mut S, Aside),
    mut stop: impl FnMut(&S) -> bool,
) -> Result<Option<u32>, RecordError> {
    let mut player = Replayer::default();
    while let Some(e) = reader.next_event()? {
        if stop(screen) {
            return Ok(None);
        }
        if let Some(n) = player.play(e, reader, screen, &mut on_cost)? {
            return Ok(Some(n));
        }
    }
    Ok(None)
}

/// [`replay`] one record at a time, for a reading of the recording that
/// feeds other consumers too: the records are handed to
/// [`Replayer::play`] in order, up to the end record.
#[derive(Debug, Clone, Default)]
pub struct Replayer {
    activated: bool,
}

impl Replayer {
    /// Plays `e`, the record `reader` has just read, on `screen` (a cost
    /// record goes to `on_cost`); `Colors used` when `e` is the end record.
    pub fn play<R: BufRead, S: RayScreen>(
        &mut self,
        e: Event,
        reader: &RecordReader<R>,
        screen: &mut S,
        on_cost: &mut impl FnMut(&mut S, Aside),
    ) -> Result<Option<u32>, RecordError> {
        let again = std::mem::replace(
            &mut self.activated,
            matches!(e, Event::Call(Call::Activate)),
        );
        match e {
            Event::Call(Call::Activate) if again => {}
            Event::Call(call) => call.apply(screen).map_err(|source| RecordError::SetMode {
                path: reader.path().to_path_buf(),
                offset: reader.record_offset(),
                source,
            })?,
            Event::Cost(w) => on_cost(screen, Aside::Cost(&w)),
            Event::Speed(speed) => on_cost(screen, Aside::Speed(speed)),
            Event::Cut => {}
            Event::End(n) => return Ok(Some(n)),
        }
        Ok(None)
    }
}
