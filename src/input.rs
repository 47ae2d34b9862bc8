//! Reading the files a user names: regular files only. A named pipe, a device or a folder
//! is refused at once with a reason, before anything waits on it: the file is opened without
//! blocking and its type read from the open handle (so it cannot be swapped between the
//! check and the read).

use std::io::Read;
use std::path::Path;

/// The bytes of the regular file at `path` (a symbolic link to one is followed).
pub fn read_bytes(path: &Path) -> std::io::Result<Vec<u8>> {
    let mut f = open(path)?;
    let meta = f.metadata()?;
    if !meta.is_file() {
        return Err(std::io::Error::other(format!("not a regular file (it is {})", kind(&meta))));
    }
    let mut out = Vec::with_capacity(meta.len().min(1 << 24) as usize);
    f.read_to_end(&mut out)?;
    Ok(out)
}

/// The text of the regular file at `path`, which must be UTF-8.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path)?)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "stream did not contain valid UTF-8"))
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn open(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    // without O_NONBLOCK, opening a named pipe waits for a writer
    std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path)
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn open(path: &Path) -> std::io::Result<std::fs::File> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::other(format!("not a regular file (it is {})", kind(&meta))));
    }
    std::fs::File::open(path)
}

/// What a file that is not a regular one is, for the message.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}
