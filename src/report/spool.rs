//! Lines of a table produced in a sweep's walk order, written in the order of its inputs.
//!
//! A sweep walks from the initial pose downwards through the inputs below 0, then upwards
//! ([`crate::analysis::walk_order`]). For inputs in increasing order (every range) the lines
//! of the walk downwards are the table's first lines in reverse: they are held in a spool
//! (memory up to a block, then a temporary file that the system removes when it is closed,
//! also when the program is killed) and written out backwards when the walk upwards starts,
//! whose lines go straight to the output. Inputs in another order (a list) are held in memory
//! and written at the end.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Bytes of spooled lines held in memory before they go to the temporary file.
pub const SPOOL_BLOCK: usize = 8 << 20;

/// Writes lines handed over in walk order into `out` in the order of the inputs.
pub struct InputOrder<'w> {
    out: &'w mut dyn Write,
    /// Whether the inputs are in increasing order, and then the index of the first at or
    /// above 0; otherwise the lines held per input.
    sorted: bool,
    split: usize,
    held: Vec<Option<Box<[u8]>>>,
    /// Spooled lines of the walk downwards: the newest block in memory, older ones in the file
    /// (their lengths in order).
    block: Vec<u8>,
    block_size: usize,
    dir: PathBuf,
    file: Option<File>,
    blocks: Vec<usize>,
    /// Whether the spool has been written out (the walk upwards has started).
    drained: bool,
}

impl<'w> InputOrder<'w> {
    /// Lines of the inputs `phi` into `out`, spooling in `dir` beyond `block_size` bytes.
    pub fn new(out: &'w mut dyn Write, phi: &[f64], dir: &Path, block_size: usize) -> Self {
        let sorted = phi.is_sorted_by(|a, b| a.total_cmp(b).is_le());
        InputOrder {
            out,
            sorted,
            split: phi.partition_point(|&p| p < 0.0),
            held: if sorted {
                Vec::new()
            } else {
                vec![None; phi.len()]
            },
            block: Vec::new(),
            block_size: block_size.max(1),
            dir: dir.to_path_buf(),
            file: None,
            blocks: Vec::new(),
            drained: false,
        }
    }

    /// The line (ending in a newline, no other) of input `k`.
    pub fn put(&mut self, k: usize, line: &[u8]) -> std::io::Result<()> {
        if !self.sorted {
            self.held[k] = Some(line.into());
            return Ok(());
        }
        if k >= self.split {
            self.drain()?;
            return self.out.write_all(line);
        }
        if self.block.len() + line.len() > self.block_size && !self.block.is_empty() {
            let file = match &mut self.file {
                Some(f) => f,
                None => self.file.insert(tempfile::tempfile_in(&self.dir)?),
            };
            file.write_all(&self.block)?;
            self.blocks.push(self.block.len());
            self.block.clear();
        }
        self.block.extend_from_slice(line);
        Ok(())
    }

    /// Writes the spooled lines backwards (once).
    fn drain(&mut self) -> std::io::Result<()> {
        if self.drained {
            return Ok(());
        }
        self.drained = true;
        let mut block = std::mem::take(&mut self.block);
        write_reversed(self.out, &block)?;
        if let Some(file) = &mut self.file {
            let mut end: u64 = self.blocks.iter().map(|&n| n as u64).sum();
            for &n in self.blocks.iter().rev() {
                end -= n as u64;
                file.seek(SeekFrom::Start(end))?;
                block.resize(n, 0);
                file.read_exact(&mut block)?;
                write_reversed(self.out, &block)?;
            }
        }
        self.file = None;
        self.blocks.clear();
        Ok(())
    }

    /// Writes what is still held.
    pub fn finish(mut self) -> std::io::Result<()> {
        if self.sorted {
            return self.drain();
        }
        for line in self.held.iter().flatten() {
            self.out.write_all(line)?;
        }
        Ok(())
    }
}

/// The lines of `block` (each ending in a newline), last first.
fn write_reversed(out: &mut dyn Write, block: &[u8]) -> std::io::Result<()> {
    let Some(body) = block.strip_suffix(b"\n") else {
        return Ok(());
    };
    for line in body.rsplit(|&b| b == b'\n') {
        out.write_all(line)?;
        out.write_all(b"\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::InputOrder;

    /// The lines of inputs `phi` handed over in walk order, through blocks of `block` bytes.
    fn ordered(phi: &[f64], block: usize) -> String {
        let dir = tempfile::tempdir().unwrap();
        let mut out = Vec::new();
        let mut w = InputOrder::new(&mut out, phi, dir.path(), block);
        for k in crate::analysis::walk_order(phi) {
            w.put(k, format!("line {k} at {}\n", phi[k]).as_bytes())
                .unwrap();
        }
        w.finish().unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        String::from_utf8(out).unwrap()
    }

    fn expected(phi: &[f64]) -> String {
        (0..phi.len())
            .map(|k| format!("line {k} at {}\n", phi[k]))
            .collect()
    }

    #[test]
    fn lines_come_out_in_the_order_of_the_inputs() {
        let range: Vec<f64> = (-700..=300).map(|i| i as f64 * 0.5).collect();
        for block in [1, 7, 64, 1000, 1 << 20] {
            assert_eq!(ordered(&range, block), expected(&range), "block {block}");
        }
        let below: Vec<f64> = (-50..0).map(f64::from).collect();
        assert_eq!(ordered(&below, 30), expected(&below));
        let above: Vec<f64> = (0..50).map(f64::from).collect();
        assert_eq!(ordered(&above, 30), expected(&above));
        let list = [30.0, -10.0, 50.0, 0.0, -0.0, -30.0, 30.0];
        assert_eq!(ordered(&list, 10), expected(&list));
        assert_eq!(ordered(&[], 10), "");
    }
}
