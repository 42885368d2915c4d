//! Bounded file reads: every file the crate reads whole (the model configuration, a params
//! file, a track profile or demo profile CSV, a bag's `metadata.yaml`) goes through
//! [`read_bytes`] or [`read_text`], every YAML text through [`check_yaml_depth`] before it is
//! parsed, and a bag's `.mcap` (read by position, never whole) is opened with
//! [`open_regular`].
//!
//! - Only a regular file is opened: a FIFO, a device (`/dev/zero`), a socket or a directory is
//!   refused from its metadata, before `open` (which blocks on a FIFO without a writer). The
//!   open itself is non-blocking and the opened file is checked again, so a file swapped for a
//!   FIFO in between cannot block either.
//! - At most `max_bytes` are read, whatever the file claims its length is (a file that grows
//!   while read, or a `/proc` file of length 0): reading stops one byte past the cap and
//!   refuses the file. Reading is therefore bounded in memory and in time.
//! - YAML nesting deeper than [`MAX_YAML_DEPTH`] is refused by a linear pre-scan: the YAML
//!   parser's time grows with the square of the depth (100,000 levels: minutes).
//!
//! The errors are `std::io::Error`s (kind `InvalidInput` for the refusals) so that each
//! caller's existing "cannot read FILE: ..." error carries them unchanged.

use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::path::Path;

/// Size cap of a model configuration YAML (the MR-73 file is 7 KB).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;
/// Size cap of a ROS 2 params file.
pub const MAX_PARAMS_FILE_BYTES: u64 = 1 << 20;
/// Size cap of a measured track profile CSV (about 1.5 million rows of three numbers).
pub const MAX_PROFILE_CSV_BYTES: u64 = 64 << 20;
/// Size cap of an accelerometer samples CSV for `metro_ride meter-csv` (an hour at 1 kHz).
pub const MAX_SAMPLES_CSV_BYTES: u64 = 256 << 20;
/// Size cap of a `--demo` profile CSV.
pub const MAX_DEMO_PROFILE_BYTES: u64 = 16 << 20;
/// Size cap of a bag's `metadata.yaml`.
pub const MAX_BAG_METADATA_BYTES: u64 = 1 << 20;
/// Deepest YAML nesting accepted (block indentation levels, `- ` entries and flow brackets
/// together; the configuration needs 4, a params file 5).
pub const MAX_YAML_DEPTH: usize = 64;

/// Linux `O_NONBLOCK` (the same value on x86-64 and aarch64): `open` of a FIFO returns at once.
#[cfg(target_os = "linux")]
const O_NONBLOCK: i32 = 0o4000;

fn refused(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

/// What a non-regular file is, for the refusal.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

fn check_regular(meta: &std::fs::Metadata, max_bytes: u64) -> io::Result<()> {
    if !meta.is_file() {
        return Err(refused(format!(
            "is {}, not a regular file (only regular files are read)",
            kind_of(meta)
        )));
    }
    if meta.len() > max_bytes {
        return Err(too_large(meta.len(), max_bytes));
    }
    Ok(())
}

fn too_large(size: u64, max_bytes: u64) -> io::Error {
    refused(format!(
        "is {size} bytes or more; at most {max_bytes} bytes are read"
    ))
}

/// Opens `path` for reading if it is a regular file of at most `max_bytes` (checked before the
/// open and again on the opened file).
pub fn open_regular(path: &Path, max_bytes: u64) -> io::Result<File> {
    check_regular(&std::fs::metadata(path)?, max_bytes)?;
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(O_NONBLOCK);
    }
    let file = options.open(path)?;
    check_regular(&file.metadata()?, max_bytes)?;
    Ok(file)
}

/// The bytes of the regular file `path`, at most `max_bytes` of them (a longer file is an
/// error, never truncated).
pub fn read_bytes(path: &Path, max_bytes: u64) -> io::Result<Vec<u8>> {
    let file = open_regular(path, max_bytes)?;
    let hint = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut bytes = Vec::with_capacity(usize::try_from(hint.min(max_bytes)).unwrap_or(0));
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(bytes.len() as u64, max_bytes));
    }
    Ok(bytes)
}

/// As [`read_bytes`], as UTF-8 text.
pub fn read_text(path: &Path, max_bytes: u64) -> io::Result<String> {
    String::from_utf8(read_bytes(path, max_bytes)?)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.utf8_error()))
}

/// A YAML text nested too deeply.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("YAML nested deeper than {max} levels at line {line}; at most {max} are read")]
pub struct DepthError {
    /// The line (1-based) where the limit was passed.
    pub line: usize,
    /// The limit.
    pub max: usize,
}

/// Refuses YAML nested deeper than `max` levels, in one linear pass over the text.
///
/// The count is an upper bound of the parser's nesting at each line: the block indentation
/// levels open at that line (a stack of indents, as a YAML parser keeps), plus the `- ` entry
/// markers that start the line after its indent (`- - - x` is three levels), plus the flow
/// brackets `[` `{` open at that point (quoted text and comments skipped). A text it accepts
/// parses in time linear in its size.
pub fn check_yaml_depth(text: &str, max: usize) -> Result<(), DepthError> {
    let mut indents: Vec<usize> = Vec::new();
    let mut flow: usize = 0;
    let mut quote: Option<char> = None;
    for (index, line) in text.lines().enumerate() {
        let depth_error = DepthError {
            line: index + 1,
            max,
        };
        let trimmed = line.trim_start_matches([' ', '\t']);
        let indent = line.len() - trimmed.len();
        let blank = trimmed.is_empty() || trimmed.starts_with('#');
        if quote.is_none() && flow == 0 && !blank {
            while indents.last().is_some_and(|&top| top > indent) {
                indents.pop();
            }
            if indents.last().is_none_or(|&top| top < indent) {
                indents.push(indent);
            }
        }
        let mut dashes = 0;
        let mut rest = trimmed;
        while quote.is_none() && (rest == "-" || rest.starts_with("- ")) {
            dashes += 1;
            rest = rest[1..].trim_start_matches([' ', '\t']);
        }
        if indents.len() + dashes + flow > max {
            return Err(depth_error);
        }
        let mut previous = ' ';
        let mut chars = rest.chars();
        while let Some(c) = chars.next() {
            match quote {
                Some('"') if c == '\\' => {
                    chars.next();
                }
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None => match c {
                    '#' if previous == ' ' || previous == '\t' => break,
                    '"' | '\'' if flow > 0 || previous == ' ' || previous == ':' => {
                        quote = Some(c);
                    }
                    '[' | '{' => {
                        flow += 1;
                        if indents.len() + dashes + flow > max {
                            return Err(depth_error);
                        }
                    }
                    ']' | '}' => flow = flow.saturating_sub(1),
                    _ => {}
                },
            }
            previous = c;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("metro_ride_read_{name}_{}", std::process::id()))
    }

    #[test]
    fn devices_directories_and_fifos_are_refused_before_open() {
        let e = read_bytes(Path::new("/dev/zero"), 1 << 20).expect_err("refused");
        assert!(e.to_string().contains("character device"), "{e}");
        let e = read_bytes(Path::new("/"), 1 << 20).expect_err("refused");
        assert!(e.to_string().contains("directory"), "{e}");
        let fifo = temp("fifo");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Without the check this open would block forever (no writer).
            let e = read_bytes(&fifo, 1 << 20).expect_err("refused");
            assert!(e.to_string().contains("FIFO"), "{e}");
            let _ = std::fs::remove_file(&fifo);
        }
    }

    #[test]
    fn files_over_the_cap_are_refused_not_truncated() {
        let path = temp("big");
        std::fs::write(&path, vec![b'x'; 1000]).expect("write");
        assert_eq!(read_bytes(&path, 1000).expect("at the cap").len(), 1000);
        let e = read_bytes(&path, 999).expect_err("over the cap");
        assert!(e.to_string().contains("at most 999 bytes"), "{e}");
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn yaml_depth_counts_blocks_dashes_and_brackets() {
        let config = include_str!("../../config/mr73.yaml");
        assert!(check_yaml_depth(config, 5).is_ok());
        assert!(check_yaml_depth(config, 2).is_err());
        let flow = format!("a: {}1{}", "[".repeat(100_000), "]".repeat(100_000));
        assert_eq!(
            check_yaml_depth(&flow, MAX_YAML_DEPTH),
            Err(DepthError { line: 1, max: 64 })
        );
        let dashes = format!("{}x\n", "- ".repeat(100));
        assert!(check_yaml_depth(&dashes, MAX_YAML_DEPTH).is_err());
        let mut block = String::new();
        for i in 0..100 {
            block.push_str(&format!("{}k{i}:\n", " ".repeat(i)));
        }
        assert!(check_yaml_depth(&block, MAX_YAML_DEPTH).is_err());
        assert!(check_yaml_depth(&block, 101).is_ok());
        // Brackets inside quotes and comments do not count.
        let quoted = format!(
            "a: \"{}\"  # {}\nb: '{}'\n",
            "[".repeat(99),
            "{".repeat(99),
            "[".repeat(99)
        );
        assert!(check_yaml_depth(&quoted, 4).is_ok());
        // Wide is fine: a long flat list.
        let wide = format!("a: [{}]\n", vec!["1"; 100_000].join(", "));
        assert!(check_yaml_depth(&wide, 4).is_ok());
    }
}
