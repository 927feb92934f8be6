//! Every file a job will write, checked before anything renders, so that a job never destroys
//! a file it was not asked to write:
//!
//! - **A scene file's outputs stay in its folder**: the paths its `[output]` names (and every
//!   frame's file of its `path`) resolve against the scene file's folder and must stay inside
//!   it or inside the working directory, symbolic links resolved; an absolute path or a `..`
//!   that leaves both is refused, naming the key. A scene file is often someone else's: the
//!   user writes elsewhere by naming the path on the command line (`--sheet`, ...), which is
//!   the user's own choice, or with [`super::Outputs::anywhere`] (`--output-anywhere`).
//! - **No two outputs are one file**, and **no output is a file the job reads** (the scene
//!   file, the views file, the meshes and their MTL files): paths are compared after
//!   resolving `.`, `..` and symbolic links, an existing file by its device and inode (so a
//!   hard link is the same file too). A collision is one error naming both.
//!
//! Each output must also be a file vkshade may write ([`crate::output::Destination`]: not a
//! directory, a socket or a block device), and its name short enough for the file system.
//!
//! A resumed run reads its manifest back and writes it again: that is the one file a job
//! both reads and writes, by design.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use super::{Job, OutputKey, SceneOrigin, Shard};
use crate::error::{InputError, Result};

/// Checks every file `job`'s frames of `shard` and its job-wide outputs will write (see the
/// module docs).
pub(super) fn check(job: &Job, shard: &Shard) -> Result<()> {
    let writes = writes(job, shard);
    let mut resolver = Resolver::default();
    let ids = distinct_files(job, &writes, &mut resolver)?;
    check_inputs(job, &writes, &ids, &mut resolver)
}

/// Every file the frames of `shard` and the job-wide outputs write.
fn writes(job: &Job, shard: &Shard) -> Vec<Write> {
    let outputs = &job.outputs;
    let mut writes: Vec<Write> = Vec::new();
    if let Some(template) = &outputs.path {
        for k in (0..job.frame_count()).filter(|&k| shard.owns(k)) {
            for file in job.files_for(&job.frame(k)) {
                writes.push(Write {
                    path: PathBuf::from(file.path),
                    owner: Owner::Frame(k, template.to_string()),
                });
            }
        }
    }
    let manifest = outputs.manifest.as_ref().map(|m| shard.file_name(m));
    let singles = [
        (OutputKey::Manifest, manifest.as_ref()),
        (OutputKey::Transforms, outputs.transforms.as_ref()),
        (OutputKey::Sheet, outputs.sheet.as_ref()),
        (OutputKey::Animation, outputs.animation.as_ref()),
    ];
    for (key, path) in singles {
        if let Some(path) = path {
            writes.push(Write { path: path.clone(), owner: Owner::Output(key) });
        }
    }
    writes
}

/// Each write checked (its name's length, what is in its place, a scene file's output inside
/// its folder) and no two of them one file: the index of each file's write, by its identity.
fn distinct_files(job: &Job, writes: &[Write], resolver: &mut Resolver) -> Result<HashMap<FileId, usize>> {
    let mut ids: HashMap<FileId, usize> = HashMap::new();
    for (i, write) in writes.iter().enumerate() {
        if let Some(why) = too_long(&write.path) {
            return Err(InputError::new(format!("{}: {why}", write.owner.describe(job, &write.path))).into());
        }
        // A directory, a socket or a block device in an output's place: before the first frame.
        crate::output::Destination::of(&write.path)?;
        let resolved = resolver.resolve(&write.path);
        check_inside(job, write, &resolved, resolver)?;
        let id = resolver.id(&write.path, resolved);
        if let Some(&first) = ids.get(&id) {
            let (a, b) = (&writes[first], write);
            let message = match (&a.owner, &b.owner) {
                (Owner::Frame(j, template), Owner::Frame(k, _)) => format!(
                    "output path `{template}` writes frames {j} and {k} to the same file `{}`: add {{frame}}, or \
                     {{view}} and the swept names, to it",
                    b.path.display()
                ),
                _ => format!(
                    "{} and {} are the same file: each output needs a file of its own",
                    a.owner.describe(job, &a.path),
                    b.owner.describe(job, &b.path)
                ),
            };
            return Err(InputError::new(message).into());
        }
        ids.insert(id, i);
    }
    Ok(ids)
}

/// A scene file's output stays inside its folder or the working directory, unless the caller
/// lets it write anywhere.
fn check_inside(job: &Job, write: &Write, resolved: &Path, resolver: &mut Resolver) -> Result<()> {
    let outputs = &job.outputs;
    let Some(origin) = outputs.scene_origin(write.owner.key()).filter(|_| !outputs.anywhere) else {
        return Ok(());
    };
    match resolver.outside(resolved, origin) {
        Some(folder) => Err(InputError::new(format!(
            "{}: `{}` is outside the scene file's folder `{}` and the working directory: a scene \
             file writes only inside them (to write there, {})",
            write.owner.describe(job, &write.path),
            write.path.display(),
            folder.display(),
            outputs.names.write_anywhere
        ))
        .into()),
        None => Ok(()),
    }
}

/// No write is a file the job reads: its scene file, views file or meshes.
fn check_inputs(
    job: &Job,
    writes: &[Write],
    ids: &HashMap<FileId, usize>,
    resolver: &mut Resolver,
) -> Result<()> {
    let inputs = job
        .inputs
        .iter()
        .map(|i| (i.path.clone(), i.what.clone()))
        .chain(job.scene.files.iter().map(|f| (f.clone(), read_what(f))));
    for (path, what) in inputs {
        let resolved = resolver.resolve(&path);
        if let Some(&i) = ids.get(&resolver.id(&path, resolved)) {
            let write = &writes[i];
            return Err(InputError::new(format!(
                "{} would write over {what} `{}`, which the job reads: write it elsewhere",
                write.owner.describe(job, &write.path),
                path.display()
            ))
            .into());
        }
    }
    Ok(())
}

/// The most bytes in one file name, and in a whole path, that Linux file systems take
/// (`NAME_MAX`, `PATH_MAX` less its NUL).
const NAME_MAX: usize = 255;
const PATH_MAX: usize = 4095;

/// Why the file system would refuse `path` for its length, if it would.
fn too_long(path: &Path) -> Option<String> {
    let bytes = path.as_os_str().len();
    if bytes > PATH_MAX {
        return Some(format!("the path is {bytes} bytes, more than the {PATH_MAX} a path may have"));
    }
    let long = path.components().map(|c| c.as_os_str()).find(|c| c.len() > NAME_MAX)?;
    Some(format!("a name in it is {} bytes, more than the {NAME_MAX} a file name may have", long.len()))
}

/// What a scene's file is, for messages.
fn read_what(path: &Path) -> String {
    let mtl = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mtl"));
    if mtl { "the material library".into() } else { "the mesh".into() }
}

/// A file the job will write and who asked for it.
struct Write {
    path: PathBuf,
    owner: Owner,
}

enum Owner {
    /// Frame `k`'s file, from the output template (as written).
    Frame(usize, String),
    /// A job-wide output.
    Output(OutputKey),
}

impl Owner {
    fn key(&self) -> OutputKey {
        match self {
            Owner::Frame(..) => OutputKey::Path,
            Owner::Output(key) => *key,
        }
    }

    /// `frame 0's file `a/0.png` (--output `a/{view}.png`)`, `--sheet `a/0.png``.
    fn describe(&self, job: &Job, path: &Path) -> String {
        match self {
            Owner::Frame(k, template) => format!(
                "frame {k}'s file `{}` ({} `{template}`)",
                path.display(),
                job.outputs.label(OutputKey::Path)
            ),
            Owner::Output(key) => format!("{} `{}`", job.outputs.label(*key), path.display()),
        }
    }
}

/// The identity of a file a path names.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum FileId {
    /// An existing file: its device and inode.
    Inode(u64, u64),
    /// A file not made yet: its absolute path, symbolic links and `..` resolved.
    Path(PathBuf),
}

/// Resolves paths, remembering the folders it has resolved (a job's frames share a few).
#[derive(Default)]
struct Resolver {
    folders: HashMap<PathBuf, PathBuf>,
    cwd: Option<PathBuf>,
}

impl Resolver {
    /// `path` made absolute with every symbolic link and `..` resolved, as far as it exists;
    /// the rest (folders a job will make) resolved by name.
    fn resolve(&mut self, path: &Path) -> PathBuf {
        let path = named(path);
        if let Ok(real) = std::fs::canonicalize(path) {
            return real;
        }
        let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let (folder, name) = match (absolute.parent(), absolute.file_name()) {
            (Some(folder), Some(name)) => (folder.to_path_buf(), PathBuf::from(name)),
            _ => return normalize(&absolute),
        };
        if let Some(real) = self.folders.get(&folder) {
            return real.join(name);
        }
        // The deepest folder that exists, then the names below it.
        let parts: Vec<Component> = folder.components().collect();
        let real = (0..=parts.len())
            .rev()
            .find_map(|n| {
                let real = std::fs::canonicalize(parts[..n].iter().collect::<PathBuf>()).ok()?;
                Some(normalize(&parts[n..].iter().fold(real, |p, c| p.join(c))))
            })
            .unwrap_or_else(|| normalize(&folder));
        self.folders.insert(folder, real.clone());
        real.join(name)
    }

    /// The file's identity: its inode where it exists, else its resolved path.
    fn id(&self, path: &Path, resolved: PathBuf) -> FileId {
        let path = named(path);
        #[cfg(unix)]
        if let Ok(meta) = std::fs::metadata(path) {
            use std::os::unix::fs::MetadataExt;
            return FileId::Inode(meta.dev(), meta.ino());
        }
        FileId::Path(resolved)
    }

    /// The scene file's folder, if `resolved` (what an output's path resolves to) is neither
    /// inside it nor inside the working directory.
    fn outside(&mut self, resolved: &Path, origin: &SceneOrigin) -> Option<PathBuf> {
        let folder =
            self.resolve(&origin.folder.join("x")).parent().map(Path::to_path_buf).unwrap_or_default();
        let cwd = self.cwd.get_or_insert_with(|| std::fs::canonicalize(".").unwrap_or_default()).clone();
        (!resolved.starts_with(&folder) && !resolved.starts_with(&cwd)).then_some(folder)
    }
}

/// The file system's name of `path`: `/dev/stdout` for `-`.
fn named(path: &Path) -> &Path {
    if path.as_os_str() == crate::output::STDOUT { Path::new("/dev/stdout") } else { path }
}

/// `path` with `.` dropped and each `..` taking the name before it away.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}
