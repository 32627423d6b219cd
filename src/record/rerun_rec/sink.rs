//! The recording's sink: the SDK's `.rrd` encoder writing through a file handle we opened
//! (the staged output's temporary file, created exclusively), instead of the SDK's file
//! sink, which opens its file again by name.
//!
//! A writer thread owns the encoder. Two producers feed it through one bounded channel, so a
//! slow disk slows the run instead of filling memory: the SDK's recording stream (static
//! data, layout, properties: a few messages) and the recorder, with the raw blocks the time
//! loop copied ([`BlockSender`]). The thread turns those into columns (`blocks`) and encodes
//! them itself: the bulk of the recording skips the SDK's batcher and forwarding threads and
//! is built, encoded, compressed and written on one thread beside the time loop. Emptied
//! blocks go back to the recorder for reuse.
//!
//! Dropping the sink (the last handle of the recording stream) finishes the stream: the
//! thread writes the footer and is joined. A write error is kept and reported when the
//! recording is finished.

use std::fs::File;
use std::io::BufWriter;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{EncodeError, Encoder, EncodingOptions};
use rerun::log::{Chunk, ChunkId, LogMsg};
use rerun::sink::{LogSink, SinkFlushError};
use rerun::{SerializedComponentColumn, StoreId, TimeColumn};

use super::blocks::{ChunkOut, Columns};
use super::capture::{BlockShape, RawBlock};
use super::RrResult;

/// Messages in flight to the writer thread at most: with raw blocks of at most
/// [`super::capture::BLOCK_BYTES`], this bounds the memory waiting for the writer.
pub(super) const QUEUE: usize = 2;

enum Command {
    Send(LogMsg),
    /// From now on, raw blocks are turned into columns by this, for the recording `StoreId`.
    Columns(Box<Columns>, StoreId),
    /// A raw block to write.
    Block(Box<RawBlock>),
    /// Flush, then answer whether the writer is still sound.
    Flush(SyncSender<bool>),
    /// Write the footer and stop.
    Finish,
}

/// Why the writer stopped: the encoder's error, kept for the recorder to report.
#[derive(Debug, thiserror::Error)]
pub enum WriteFailure {
    /// A message could not be written.
    #[error("could not write the recording: {0}")]
    Append(#[source] EncodeError),
    /// The buffered data could not be flushed.
    #[error("could not flush the recording: {0}")]
    Flush(#[source] EncodeError),
    /// The end of the stream (the footer) could not be written.
    #[error("could not finish the recording: {0}")]
    Finish(#[source] EncodeError),
    /// A block's columns could not be built.
    #[error("could not build the recording's columns: {0}")]
    Columns(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// A raw block came before the writer knew how to turn it into columns.
    #[error("a block of samples came before the recording was set up")]
    NotSetUp,
}

/// Where the writer leaves its first failure.
pub type FailureSlot = Arc<Mutex<Option<WriteFailure>>>;

/// An `.rrd` encoder on a file handle, in a writer thread.
pub struct HandleSink {
    tx: Mutex<Option<SyncSender<Command>>>,
    thread: Mutex<Option<JoinHandle<()>>>,
    error: FailureSlot,
}

/// The recorder's side of the writer: raw blocks in, emptied blocks back.
pub struct BlockSender {
    tx: SyncSender<Command>,
    spare: Receiver<RawBlock>,
}

impl BlockSender {
    /// Tell the writer how to turn blocks into columns (once, before the first block).
    pub fn set_columns(&self, columns: Columns, store: StoreId) {
        let _ = self.tx.send(Command::Columns(Box::new(columns), store));
    }

    /// Hand a block to the writer; waits while the writer is [`QUEUE`] blocks behind. A
    /// writer that has stopped (after an error) drops it; the error is reported at the end.
    pub fn send(&self, block: RawBlock) {
        let _ = self.tx.send(Command::Block(Box::new(block)));
    }

    /// An emptied block to fill next, if the writer has handed one back.
    pub fn spare(&self) -> Option<RawBlock> {
        self.spare.try_recv().ok()
    }
}

impl HandleSink {
    /// Start encoding into `file` (compressed, as the SDK writes files), for messages only.
    pub fn new(file: File) -> std::io::Result<(HandleSink, BlockSender, FailureSlot)> {
        Self::start(file, None)
    }

    /// [`Self::new`], for raw blocks of `shape` too: the writer first makes a block of that
    /// shape ready for the recorder ([`RawBlock::prepare`]), to be filled after the small
    /// first block ([`super::capture::block_steps`]), and makes every block it hands back
    /// ready again: the first when it comes back, and by then the second is being filled,
    /// so the time loop finds a ready block at every hand-over while the writer keeps up.
    pub fn with_blocks(
        file: File,
        shape: BlockShape,
    ) -> std::io::Result<(HandleSink, BlockSender, FailureSlot)> {
        Self::start(file, Some(shape))
    }

    fn start(
        file: File,
        shape: Option<BlockShape>,
    ) -> std::io::Result<(HandleSink, BlockSender, FailureSlot)> {
        let disk = file.try_clone()?;
        let writer = BufWriter::with_capacity(1 << 20, file);
        let encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            writer,
        )
        .map_err(std::io::Error::other)?;
        let (tx, rx) = mpsc::sync_channel(QUEUE);
        // Blocks back for reuse: at most the ones in flight, so it never holds more.
        let (spare_tx, spare) = mpsc::sync_channel(QUEUE + 2);
        let error = Arc::new(Mutex::new(None));
        let thread = std::thread::Builder::new()
            .name("rrd_writer".into())
            .spawn({
                let error = Arc::clone(&error);
                move || {
                    if let Some(shape) = &shape {
                        let mut block = RawBlock::default();
                        block.prepare(shape);
                        let _ = spare_tx.try_send(block);
                    }
                    write_all(encoder, &disk, shape.as_ref(), rx, spare_tx, &error)
                }
            })?;
        Ok((
            HandleSink {
                tx: Mutex::new(Some(tx.clone())),
                thread: Mutex::new(Some(thread)),
                error: Arc::clone(&error),
            },
            BlockSender { tx, spare },
            error,
        ))
    }
}

/// Chunks encoded straight into the file, as the SDK's forwarding thread would hand them to
/// the sink.
struct Direct<'a> {
    encoder: &'a mut Encoder<BufWriter<File>>,
    store: &'a StoreId,
}

impl ChunkOut for Direct<'_> {
    fn send_columns(
        &mut self,
        path: &str,
        times: &[TimeColumn; 2],
        columns: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> RrResult {
        // What `RecordingStream::send_columns` builds.
        let indexes = times
            .iter()
            .map(|col| (*col.timeline().name(), col.clone()))
            .collect();
        let components = columns
            .into_iter()
            .map(|column| (column.descriptor, column.list_array))
            .collect();
        let chunk = Chunk::from_auto_row_ids(ChunkId::new(), path.into(), indexes, components)?;
        let msg = LogMsg::ArrowMsg(self.store.clone(), chunk.to_arrow_msg()?);
        self.encoder
            .append(&msg)
            .map_err(|e| Box::new(WriteFailure::Append(e)))?;
        Ok(())
    }
}

/// Write what arrives on `rx` until `Finish`, then the footer. `disk` is the encoder's file
/// (another handle to it): after each block the file is synced, beside the run, so that
/// the commit's sync at the end finds little left to write (measured on the paper scenario:
/// 3 to 5 ms left against 9 to 12 ms). A file that cannot be synced (a device, a FIFO) is
/// not an error here; the commit's sync decides.
fn write_all(
    mut encoder: Encoder<BufWriter<File>>,
    disk: &File,
    shape: Option<&BlockShape>,
    rx: Receiver<Command>,
    spare: SyncSender<RawBlock>,
    error: &Mutex<Option<WriteFailure>>,
) {
    let fail = |e: WriteFailure| {
        let mut slot = error.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    };
    let mut columns: Option<(Box<Columns>, StoreId)> = None;
    while let Ok(cmd) = rx.recv() {
        match cmd {
            Command::Send(msg) => {
                if let Err(e) = encoder.append(&msg) {
                    fail(WriteFailure::Append(e));
                    return;
                }
            }
            Command::Columns(c, store) => columns = Some((c, store)),
            Command::Block(mut block) => {
                let Some((c, store)) = columns.as_mut() else {
                    fail(WriteFailure::NotSetUp);
                    return;
                };
                let mut out = Direct {
                    encoder: &mut encoder,
                    store,
                };
                if let Err(e) = c.send(&block, &mut out) {
                    fail(match e.downcast::<WriteFailure>() {
                        Ok(w) => *w,
                        Err(e) => WriteFailure::Columns(e),
                    });
                    return;
                }
                match shape {
                    Some(shape) => block.prepare(shape),
                    None => block.clear(),
                }
                let _ = spare.try_send(*block);
                if let Err(e) = encoder.flush_blocking() {
                    fail(WriteFailure::Flush(e));
                    return;
                }
                let _ = disk.sync_data();
            }
            Command::Finish => break,
            Command::Flush(done) => {
                let ok = match encoder.flush_blocking() {
                    Ok(()) => true,
                    Err(e) => {
                        fail(WriteFailure::Flush(e));
                        false
                    }
                };
                let _ = done.send(ok);
            }
        }
    }
    if let Err(e) = encoder.finish().and_then(|()| encoder.flush_blocking()) {
        fail(WriteFailure::Finish(e));
    }
}

impl LogSink for HandleSink {
    fn send(&self, msg: LogMsg) {
        if let Some(tx) = self.tx.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
            // A writer that has stopped (after an error) drops what follows; the error is
            // reported at the end.
            let _ = tx.send(Command::Send(msg));
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let (done_tx, done_rx) = mpsc::sync_channel(1);
        let sent = self
            .tx
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
            .is_some_and(|tx| tx.send(Command::Flush(done_tx)).is_ok());
        if !sent {
            return Err(SinkFlushError::failed(self.error_text()));
        }
        match done_rx.recv_timeout(timeout) {
            Ok(true) => Ok(()),
            Ok(false) => Err(SinkFlushError::failed(self.error_text())),
            Err(mpsc::RecvTimeoutError::Timeout) => Err(SinkFlushError::Timeout),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                Err(SinkFlushError::failed(self.error_text()))
            }
        }
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl HandleSink {
    fn error_text(&self) -> String {
        self.error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
            .map_or_else(
                || "the recording's writer stopped".into(),
                |e| e.to_string(),
            )
    }
}

impl Drop for HandleSink {
    fn drop(&mut self) {
        // The thread writes the footer and ends (the recorder's sender may still be open).
        if let Some(tx) = self.tx.lock().unwrap_or_else(|p| p.into_inner()).take() {
            let _ = tx.send(Command::Finish);
        }
        if let Some(t) = self.thread.lock().unwrap_or_else(|p| p.into_inner()).take() {
            let _ = t.join();
        }
    }
}
