//! What a generated module may be called. The model's name (its file's stem)
//! names the module's files, its C symbols, its Rust and Python module and its
//! Julia module; a name that is a keyword, that shadows a library module the
//! generated code or its users import, that is the name of another generated
//! file, or that is no identifier at all would give files that overwrite each
//! other or do not build. Such a name gets `model_` in front or `_model`
//! behind, and the reason is given to be said.

/// The module name chosen for a model name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModuleName {
    /// The name: ASCII letters, digits and underscores, starting with a letter,
    /// and none of the reserved names of any target language.
    pub name: String,
    /// Why it is not the model's name, when it is not.
    pub reason: Option<String>,
}

/// Names no module may take, by why (compared without regard to case, since
/// Julia capitalizes the module's name and some file systems ignore case).
const RESERVED: &[(&str, &[&str])] = &[
    (
        "the name of another generated file (example.c, main.rs, the FMU's fmi2.c)",
        &["example", "main", "fmi2"],
    ),
    (
        "a keyword of C",
        &[
            "auto", "break", "case", "char", "const", "continue", "default", "do", "double",
            "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
            "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
            "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "bool",
        ],
    ),
    (
        "the name of a C standard header (NAME.h would stand beside it)",
        &[
            "assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646",
            "limits", "locale", "math", "setjmp", "signal", "stdalign", "stdarg", "stdatomic",
            "stdbool", "stddef", "stdint", "stdio", "stdlib", "stdnoreturn", "string", "tgmath",
            "threads", "time", "uchar", "wchar", "wctype",
        ],
    ),
    (
        "a keyword of Rust, or a crate every Rust program sees",
        &[
            "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum",
            "extern", "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod",
            "move", "mut", "pub", "ref", "return", "self", "static", "struct", "super", "trait",
            "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do",
            "final", "gen", "macro", "override", "priv", "try", "typeof", "unsized", "virtual",
            "yield", "union", "std", "core", "alloc",
        ],
    ),
    (
        "a keyword of Python",
        &[
            "false", "none", "true", "and", "as", "assert", "async", "await", "break", "class",
            "continue", "def", "del", "elif", "else", "except", "finally", "for", "from",
            "global", "if", "import", "in", "is", "lambda", "nonlocal", "not", "or", "pass",
            "raise", "return", "try", "while", "with", "yield", "match", "case", "type",
        ],
    ),
    (
        "the name of a module the generated Python imports (NumPy, SciPy)",
        &["numpy", "scipy"],
    ),
    (
        // a module beside a script shadows the standard library's for it
        "the name of a module of Python's standard library",
        PYTHON_STANDARD_LIBRARY,
    ),
    (
        "a keyword of Julia",
        &[
            "baremodule", "begin", "break", "catch", "const", "continue", "do", "else",
            "elseif", "end", "export", "false", "finally", "for", "function", "global", "if",
            "import", "let", "local", "macro", "module", "quote", "return", "struct", "true",
            "try", "using", "while", "abstract", "mutable", "primitive", "type", "where", "in",
            "isa", "outer", "public",
        ],
    ),
    (
        "the name of a Julia module or type the generated Julia needs (Base, Core, Main, String, Float64)",
        &["base", "core", "main", "string", "float64"],
    ),
    (
        "a keyword of MATLAB",
        &[
            "break", "case", "catch", "classdef", "continue", "else", "elseif", "end", "for",
            "function", "global", "if", "otherwise", "parfor", "persistent", "return", "spmd",
            "switch", "try", "while",
        ],
    ),
];

/// `sys.stdlib_module_names` of Python 3.11 without the private ones.
const PYTHON_STANDARD_LIBRARY: &[&str] = &[
    "abc",
    "aifc",
    "antigravity",
    "argparse",
    "array",
    "ast",
    "asynchat",
    "asyncio",
    "asyncore",
    "atexit",
    "audioop",
    "base64",
    "bdb",
    "binascii",
    "bisect",
    "builtins",
    "bz2",
    "cprofile",
    "calendar",
    "cgi",
    "cgitb",
    "chunk",
    "cmath",
    "cmd",
    "code",
    "codecs",
    "codeop",
    "collections",
    "colorsys",
    "compileall",
    "concurrent",
    "configparser",
    "contextlib",
    "contextvars",
    "copy",
    "copyreg",
    "crypt",
    "csv",
    "ctypes",
    "curses",
    "dataclasses",
    "datetime",
    "dbm",
    "decimal",
    "difflib",
    "dis",
    "distutils",
    "doctest",
    "email",
    "encodings",
    "ensurepip",
    "enum",
    "errno",
    "faulthandler",
    "fcntl",
    "filecmp",
    "fileinput",
    "fnmatch",
    "fractions",
    "ftplib",
    "functools",
    "gc",
    "genericpath",
    "getopt",
    "getpass",
    "gettext",
    "glob",
    "graphlib",
    "grp",
    "gzip",
    "hashlib",
    "heapq",
    "hmac",
    "html",
    "http",
    "idlelib",
    "imaplib",
    "imghdr",
    "imp",
    "importlib",
    "inspect",
    "io",
    "ipaddress",
    "itertools",
    "json",
    "keyword",
    "lib2to3",
    "linecache",
    "locale",
    "logging",
    "lzma",
    "mailbox",
    "mailcap",
    "marshal",
    "math",
    "mimetypes",
    "mmap",
    "modulefinder",
    "msilib",
    "msvcrt",
    "multiprocessing",
    "netrc",
    "nis",
    "nntplib",
    "nt",
    "ntpath",
    "nturl2path",
    "numbers",
    "opcode",
    "operator",
    "optparse",
    "os",
    "ossaudiodev",
    "pathlib",
    "pdb",
    "pickle",
    "pickletools",
    "pipes",
    "pkgutil",
    "platform",
    "plistlib",
    "poplib",
    "posix",
    "posixpath",
    "pprint",
    "profile",
    "pstats",
    "pty",
    "pwd",
    "py_compile",
    "pyclbr",
    "pydoc",
    "pydoc_data",
    "pyexpat",
    "queue",
    "quopri",
    "random",
    "re",
    "readline",
    "reprlib",
    "resource",
    "rlcompleter",
    "runpy",
    "sched",
    "secrets",
    "select",
    "selectors",
    "shelve",
    "shlex",
    "shutil",
    "signal",
    "site",
    "smtpd",
    "smtplib",
    "sndhdr",
    "socket",
    "socketserver",
    "spwd",
    "sqlite3",
    "sre_compile",
    "sre_constants",
    "sre_parse",
    "ssl",
    "stat",
    "statistics",
    "string",
    "stringprep",
    "struct",
    "subprocess",
    "sunau",
    "symtable",
    "sys",
    "sysconfig",
    "syslog",
    "tabnanny",
    "tarfile",
    "telnetlib",
    "tempfile",
    "termios",
    "textwrap",
    "this",
    "threading",
    "time",
    "timeit",
    "tkinter",
    "token",
    "tokenize",
    "tomllib",
    "trace",
    "traceback",
    "tracemalloc",
    "tty",
    "turtle",
    "turtledemo",
    "types",
    "typing",
    "unicodedata",
    "unittest",
    "urllib",
    "uu",
    "uuid",
    "venv",
    "warnings",
    "wave",
    "weakref",
    "webbrowser",
    "winreg",
    "winsound",
    "wsgiref",
    "xdrlib",
    "xml",
    "xmlrpc",
    "zipapp",
    "zipfile",
    "zipimport",
    "zlib",
    "zoneinfo",
];

/// Why `name` may not name a module, if it may not.
fn reserved(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    RESERVED
        .iter()
        .find(|(_, names)| names.contains(&lower.as_str()))
        .map(|(why, _)| *why)
}

/// The module name for a model called `model` (its file's stem).
///
/// ```
/// use codegen::module_name;
/// assert_eq!(module_name("double_pendulum").name, "double_pendulum");
/// assert_eq!(module_name("double_pendulum").reason, None);
/// let m = module_name("example");
/// assert_eq!(m.name, "example_model");
/// assert!(m.reason.unwrap().contains("another generated file"));
/// assert_eq!(module_name("2link").name, "model_2link");
/// assert_eq!(module_name("Base").name, "Base_model");
/// assert_eq!(module_name("ü").name, "model__");
/// ```
pub fn module_name(model: &str) -> ModuleName {
    let mut name: String = model
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let mut why: Vec<String> = Vec::new();
    if name != model {
        why.push("it has characters an identifier cannot hold".into());
    }
    if !name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        why.push("an identifier starts with a letter".into());
        name.insert_str(0, "model_");
    }
    if let Some(r) = reserved(&name) {
        why.push(format!("`{name}` is {r}"));
        name.push_str("_model");
    }
    let reason = (!why.is_empty()).then(|| {
        format!(
            "the model's name `{model}` cannot name the module ({}): it is named `{name}`",
            why.join("; ")
        )
    });
    ModuleName { name, reason }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_chosen_name_is_an_identifier_and_reserved_by_none() {
        let mut stems: Vec<String> = RESERVED
            .iter()
            .flat_map(|(_, n)| n.iter().map(|s| s.to_string()))
            .collect();
        stems.extend(
            ["_", "__", "2link", "ü", "café", "a-b", "", "Main", "NUMPY"].map(String::from),
        );
        for stem in stems {
            let m = module_name(&stem);
            assert!(
                m.name.starts_with(|c: char| c.is_ascii_alphabetic()),
                "{stem}: {}",
                m.name
            );
            assert!(m
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_'));
            assert_eq!(reserved(&m.name), None, "{stem}: {}", m.name);
            assert_eq!(m.reason.is_some(), m.name != stem, "{stem}");
        }
    }
}
