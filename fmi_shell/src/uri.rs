//! Resource-location URIs as FMI masters pass them to `fmi2Instantiate`.
//!
//! FMI 2.0 §2.1.5 asks for a URI (RFC 3986) of the unzipped `resources/` folder. Masters in
//! use pass `file:///abs/path` (fmpy, via `pathlib.Path.as_uri()`), `file:/abs/path`
//! (Dymola, fmusim), `file://localhost/abs/path` and even `file:////abs/path`; paths are
//! percent-encoded, may contain spaces or non-ASCII characters, and may end with a slash.

use std::path::PathBuf;

/// Why a resource location could not be turned into a local folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum UriError {
    NotFileScheme(String),
    RemoteHost(String),
    BadPercentEncoding(String),
    NotUtf8(String),
}

impl std::fmt::Display for UriError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            UriError::NotFileScheme(u) => write!(f, "resource location '{u}' is not a file: URI"),
            UriError::RemoteHost(u) => write!(f, "resource location '{u}' names a remote host"),
            UriError::BadPercentEncoding(u) => write!(f, "resource location '{u}' has a malformed %-escape"),
            UriError::NotUtf8(u) => write!(f, "resource location '{u}' does not decode to UTF-8"),
        }
    }
}

impl std::error::Error for UriError {}

/// Decodes `%XX` escapes (RFC 3986 §2.1).
pub fn percent_decode(text: &str) -> Option<Vec<u8>> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let hex = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(out)
}

/// The local folder a `file:` URI names.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, UriError> {
    let rest = match (uri.get(..5), uri.get(5..)) {
        (Some(scheme), Some(rest)) if scheme.eq_ignore_ascii_case("file:") => rest,
        _ => return Err(UriError::NotFileScheme(uri.to_owned())),
    };
    let path = if let Some(after) = rest.strip_prefix("//") {
        // An authority follows: empty or "localhost" are local; "//" then "/" is the
        // four-slash form some masters write.
        let (host, path) = match after.find('/') {
            Some(i) => (&after[..i], &after[i..]),
            None => (after, "/"),
        };
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(UriError::RemoteHost(uri.to_owned()));
        }
        path
    } else {
        rest
    };
    // Query or fragment parts are not part of the path.
    let path = path.split(['?', '#']).next().unwrap_or(path);
    let bytes = percent_decode(path).ok_or_else(|| UriError::BadPercentEncoding(uri.to_owned()))?;
    let decoded = String::from_utf8(bytes).map_err(|_| UriError::NotUtf8(uri.to_owned()))?;
    // Collapse the leading run of slashes of the four-slash form to one.
    let trimmed = decoded.trim_start_matches('/');
    Ok(PathBuf::from(format!("/{trimmed}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_in_use_all_name_the_same_folder() {
        let want = PathBuf::from("/tmp/fmu x/resources/");
        for uri in [
            "file:///tmp/fmu%20x/resources/",
            "file:/tmp/fmu%20x/resources/",
            "file://localhost/tmp/fmu%20x/resources/",
            "file:////tmp/fmu%20x/resources/",
            "FILE:/tmp/fmu x/resources/",
        ] {
            assert_eq!(file_uri_to_path(uri), Ok(want.clone()), "{uri}");
        }
    }

    #[test]
    fn non_ascii_is_percent_decoded_as_utf8() {
        assert_eq!(file_uri_to_path("file:///home/j%C3%B6rg/Gr%C3%BC%C3%9Fe"), Ok(PathBuf::from("/home/jörg/Grüße")));
    }

    #[test]
    fn bad_locations_are_errors() {
        assert!(matches!(file_uri_to_path("http://x/y"), Err(UriError::NotFileScheme(_))));
        assert!(matches!(file_uri_to_path("file://server/share"), Err(UriError::RemoteHost(_))));
        assert!(matches!(file_uri_to_path("file:///a%2"), Err(UriError::BadPercentEncoding(_))));
        assert!(matches!(file_uri_to_path("file:///a%zz"), Err(UriError::BadPercentEncoding(_))));
        assert!(matches!(file_uri_to_path("file:///%ff%fe"), Err(UriError::NotUtf8(_))));
        assert!(matches!(file_uri_to_path(""), Err(UriError::NotFileScheme(_))));
        assert!(matches!(file_uri_to_path("fiлe:/x"), Err(UriError::NotFileScheme(_))));
    }
}
