//! Lua 5.4 patterns (`string.find`, `match`, `gmatch`, `gsub`), matched in Rust so that every
//! step is charged to the script call's budget. Lua's own matcher runs inside one C function,
//! where the instruction hook never fires, and backtracking patterns can take O(n^k) steps on
//! a subject of length n: no up-front charge by length can bound that, counting steps does.
//!
//! The semantics follow Lua 5.4's `lstrlib.c` (C locale character classes, 32 captures, a
//! matcher recursion depth of 200); `tests/scripts.rs` compares the results with the real
//! library on a corpus of subjects and patterns.

/// Captures a pattern may have (Lua's LUA_MAXCAPTURES).
pub const MAX_CAPTURES: usize = 32;
/// Nested matcher calls (Lua's MAXCCALLS for patterns): a deeper pattern is "too complex".
pub const MAX_DEPTH: usize = 200;
/// Pattern or subject bytes compared at once for one step (memcmp is fast; a step is not).
pub const BYTES_PER_STEP: usize = 32;

const UNFINISHED: isize = -1;
const POSITION: isize = -2;

#[derive(Clone, Debug, PartialEq)]
pub enum PatError {
    /// The pattern (or replacement) is malformed; Lua's message.
    Bad(String),
    /// The call's budget ran out while matching.
    Budget,
}

fn bad<T>(m: impl Into<String>) -> Result<T, PatError> {
    Err(PatError::Bad(m.into()))
}

/// One capture: a position (1-based, as Lua returns it) or a byte range of the subject.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cap {
    Pos(usize),
    Str(usize, usize),
}

/// Whether `c` is in the class `%cl` (C locale), or equals `cl` when it is not a class letter.
pub fn class(c: u8, cl: u8) -> bool {
    let r = match cl.to_ascii_lowercase() {
        b'a' => c.is_ascii_alphabetic(),
        b'c' => c.is_ascii_control(),
        b'd' => c.is_ascii_digit(),
        b'g' => c.is_ascii_graphic(),
        b'l' => c.is_ascii_lowercase(),
        b'p' => c.is_ascii_punctuation(),
        // C's isspace includes \v, which Rust's is_ascii_whitespace does not.
        b's' => c == b' ' || (b'\t'..=b'\r').contains(&c),
        b'u' => c.is_ascii_uppercase(),
        b'w' => c.is_ascii_alphanumeric(),
        b'x' => c.is_ascii_hexdigit(),
        _ => return cl == c,
    };
    if cl.is_ascii_uppercase() {
        !r
    } else {
        r
    }
}

/// The matcher over one subject and one pattern, with the steps it may still take.
pub struct Matcher<'a> {
    pub src: &'a [u8],
    pub pat: &'a [u8],
    level: usize,
    cap: [(usize, isize); MAX_CAPTURES],
    depth: usize,
    /// Steps left before `PatError::Budget`.
    pub left: u64,
    /// Steps taken.
    pub steps: u64,
}

type R = Result<Option<usize>, PatError>;

impl<'a> Matcher<'a> {
    pub fn new(src: &'a [u8], pat: &'a [u8], left: u64) -> Matcher<'a> {
        Matcher { src, pat, level: 0, cap: [(0, 0); MAX_CAPTURES], depth: 0, left, steps: 0 }
    }

    pub fn step(&mut self, n: u64) -> Result<(), PatError> {
        if self.left < n {
            self.left = 0;
            return Err(PatError::Budget);
        }
        self.left -= n;
        self.steps += n;
        Ok(())
    }

    /// Charges for comparing or copying `bytes` bytes.
    pub fn bytes(&mut self, bytes: usize) -> Result<(), PatError> {
        self.step(1 + (bytes / BYTES_PER_STEP) as u64)
    }

    /// The pattern byte at `i`, or 0 past the end (C reads the string's terminating NUL).
    fn p(&self, i: usize) -> u8 {
        self.pat.get(i).copied().unwrap_or(0)
    }

    /// Matches the pattern from byte `p` against the subject from byte `s`, afresh (no
    /// captures yet); the end of the match.
    pub fn run(&mut self, s: usize, p: usize) -> R {
        self.level = 0;
        self.depth = 0;
        self.do_match(s, p)
    }

    fn do_match(&mut self, s: usize, p: usize) -> R {
        if self.depth >= MAX_DEPTH {
            return bad("pattern too complex");
        }
        self.depth += 1;
        let r = self.match_here(s, p);
        self.depth -= 1;
        r
    }

    fn match_here(&mut self, mut s: usize, mut p: usize) -> R {
        loop {
            self.step(1)?;
            if p == self.pat.len() {
                return Ok(Some(s));
            }
            match self.pat[p] {
                b'(' => {
                    return if self.p(p + 1) == b')' {
                        self.start_capture(s, p + 2, POSITION)
                    } else {
                        self.start_capture(s, p + 1, UNFINISHED)
                    };
                }
                b')' => return self.end_capture(s, p + 1),
                b'$' if p + 1 == self.pat.len() => return Ok((s == self.src.len()).then_some(s)),
                b'%' if self.p(p + 1) == b'b' => match self.match_balance(s, p + 2)? {
                    Some(e) => {
                        s = e;
                        p += 4;
                        continue;
                    }
                    None => return Ok(None),
                },
                b'%' if self.p(p + 1) == b'f' => {
                    p += 2;
                    if self.p(p) != b'[' {
                        return bad("missing '[' after '%f' in pattern");
                    }
                    let ep = self.class_end(p)?;
                    let prev = if s == 0 { 0 } else { self.src[s - 1] };
                    let cur = self.src.get(s).copied().unwrap_or(0);
                    if !self.bracket(prev, p, ep - 1)? && self.bracket(cur, p, ep - 1)? {
                        p = ep;
                        continue;
                    }
                    return Ok(None);
                }
                b'%' if self.p(p + 1).is_ascii_digit() => match self.match_capture(s, self.p(p + 1))? {
                    Some(e) => {
                        s = e;
                        p += 2;
                        continue;
                    }
                    None => return Ok(None),
                },
                _ => {}
            }
            // A single-character class, maybe with a quantifier.
            let ep = self.class_end(p)?;
            let q = self.p(ep);
            if !self.single(s, p, ep)? {
                if matches!(q, b'*' | b'?' | b'-') {
                    p = ep + 1;
                    continue;
                }
                return Ok(None);
            }
            match q {
                b'?' => {
                    if let Some(e) = self.do_match(s + 1, ep + 1)? {
                        return Ok(Some(e));
                    }
                    p = ep + 1;
                }
                b'+' => return self.max_expand(s + 1, p, ep),
                b'*' => return self.max_expand(s, p, ep),
                b'-' => return self.min_expand(s, p, ep),
                _ => {
                    s += 1;
                    p = ep;
                }
            }
        }
    }

    /// The end of the single-character class starting at `p`.
    fn class_end(&mut self, mut p: usize) -> Result<usize, PatError> {
        let c = self.pat[p];
        p += 1;
        if c == b'%' {
            if p >= self.pat.len() {
                return bad("malformed pattern (ends with '%')");
            }
            return Ok(p + 1);
        }
        if c == b'[' {
            let from = p;
            if self.p(p) == b'^' {
                p += 1;
            }
            loop {
                if p >= self.pat.len() {
                    return bad("malformed pattern (missing ']')");
                }
                let c = self.pat[p];
                p += 1;
                if c == b'%' && p < self.pat.len() {
                    p += 1;
                }
                if self.p(p) == b']' {
                    break;
                }
            }
            // A long set is scanned again on every use: charge its length.
            self.bytes(p - from)?;
            return Ok(p + 1);
        }
        Ok(p)
    }

    /// Whether `c` is in the set `[...]` from `p` (its '[') to `ec` (its ']').
    fn bracket(&mut self, c: u8, mut p: usize, ec: usize) -> Result<bool, PatError> {
        let mut sig = true;
        if self.pat[p + 1] == b'^' {
            sig = false;
            p += 1;
        }
        loop {
            p += 1;
            if p >= ec {
                return Ok(!sig);
            }
            self.step(1)?;
            if self.pat[p] == b'%' {
                p += 1;
                if class(c, self.pat[p]) {
                    return Ok(sig);
                }
            } else if self.pat[p + 1] == b'-' && p + 2 < ec {
                p += 2;
                if self.pat[p - 2] <= c && c <= self.pat[p] {
                    return Ok(sig);
                }
            } else if self.pat[p] == c {
                return Ok(sig);
            }
        }
    }

    fn single(&mut self, s: usize, p: usize, ep: usize) -> Result<bool, PatError> {
        let Some(&c) = self.src.get(s) else { return Ok(false) };
        Ok(match self.pat[p] {
            b'.' => true,
            b'%' => class(c, self.pat[p + 1]),
            b'[' => self.bracket(c, p, ep - 1)?,
            pc => pc == c,
        })
    }

    fn max_expand(&mut self, s: usize, p: usize, ep: usize) -> R {
        let mut i = 0;
        while self.single(s + i, p, ep)? {
            self.step(1)?;
            i += 1;
        }
        loop {
            if let Some(e) = self.do_match(s + i, ep + 1)? {
                return Ok(Some(e));
            }
            if i == 0 {
                return Ok(None);
            }
            i -= 1;
        }
    }

    fn min_expand(&mut self, mut s: usize, p: usize, ep: usize) -> R {
        loop {
            if let Some(e) = self.do_match(s, ep + 1)? {
                return Ok(Some(e));
            }
            if self.single(s, p, ep)? {
                s += 1;
            } else {
                return Ok(None);
            }
        }
    }

    fn start_capture(&mut self, s: usize, p: usize, what: isize) -> R {
        if self.level >= MAX_CAPTURES {
            return bad("too many captures");
        }
        self.cap[self.level] = (s, what);
        self.level += 1;
        let r = self.do_match(s, p)?;
        if r.is_none() {
            self.level -= 1;
        }
        Ok(r)
    }

    fn end_capture(&mut self, s: usize, p: usize) -> R {
        let Some(l) = (0..self.level).rev().find(|&l| self.cap[l].1 == UNFINISHED) else {
            return bad("invalid pattern capture");
        };
        self.cap[l].1 = (s - self.cap[l].0) as isize;
        let r = self.do_match(s, p)?;
        if r.is_none() {
            self.cap[l].1 = UNFINISHED;
        }
        Ok(r)
    }

    fn match_balance(&mut self, s: usize, p: usize) -> R {
        if p + 1 >= self.pat.len() {
            return bad("malformed pattern (missing arguments to '%b')");
        }
        if self.src.get(s) != Some(&self.pat[p]) {
            return Ok(None);
        }
        let (b, e) = (self.pat[p], self.pat[p + 1]);
        let mut open = 1;
        for i in s + 1..self.src.len() {
            self.step(1)?;
            let c = self.src[i];
            if c == e {
                open -= 1;
                if open == 0 {
                    return Ok(Some(i + 1));
                }
            } else if c == b {
                open += 1;
            }
        }
        Ok(None)
    }

    fn match_capture(&mut self, s: usize, digit: u8) -> R {
        let l = digit as isize - b'1' as isize;
        if l < 0 || l as usize >= self.level || self.cap[l as usize].1 == UNFINISHED {
            return bad(format!("invalid capture index %{}", l + 1));
        }
        let (init, len) = self.cap[l as usize];
        // A position capture has no text: Lua compares with a length of (size_t)-2, which
        // never fits.
        if len < 0 {
            return Ok(None);
        }
        let len = len as usize;
        self.bytes(len)?;
        if self.src.len() - s >= len && self.src[init..init + len] == self.src[s..s + len] {
            Ok(Some(s + len))
        } else {
            Ok(None)
        }
    }

    /// Capture `i` of the match `s..e` (the whole match when there are none and `i` is 0).
    pub fn capture(&self, i: usize, s: usize, e: usize) -> Result<Cap, PatError> {
        if i >= self.level {
            if i != 0 {
                return bad(format!("invalid capture index %{}", i + 1));
            }
            return Ok(Cap::Str(s, e));
        }
        let (init, len) = self.cap[i];
        match len {
            UNFINISHED => bad("unfinished capture"),
            POSITION => Ok(Cap::Pos(init + 1)),
            l => Ok(Cap::Str(init, init + l as usize)),
        }
    }

    /// All captures of the match `s..e`; with `whole`, the whole match when there are none.
    pub fn captures(&self, s: usize, e: usize, whole: bool) -> Result<Vec<Cap>, PatError> {
        let n = if self.level == 0 && whole { 1 } else { self.level };
        (0..n).map(|i| self.capture(i, s, e)).collect()
    }
}

/// Lua's posrelatI: a 1-based start position from `pos` (negative counts from the end).
pub fn start_position(pos: i64, len: usize) -> usize {
    if pos > 0 {
        pos as usize
    } else if pos == 0 || pos.unsigned_abs() > len as u64 {
        1
    } else {
        (len as i64 + pos + 1) as usize
    }
}

fn no_specials(p: &[u8]) -> bool {
    !p.iter().any(|c| b"^$*+?.([%-".contains(c))
}

/// What `find` or `match` found: the match's byte range and its captures.
#[derive(Debug, PartialEq)]
pub struct Found {
    pub start: usize,
    pub end: usize,
    pub caps: Vec<Cap>,
}

/// `string.find` (`find`) or `string.match`: the first match at or after `init`.
pub fn find(m: &mut Matcher, init: Option<i64>, plain: bool, find: bool) -> Result<Option<Found>, PatError> {
    let (src, pat) = (m.src, m.pat);
    let init = start_position(init.unwrap_or(1), src.len());
    if init > src.len() + 1 {
        return Ok(None);
    }
    let start = init - 1;
    if find && (plain || no_specials(pat)) {
        if pat.is_empty() {
            return Ok(Some(Found { start, end: start, caps: Vec::new() }));
        }
        if pat.len() > src.len() - start {
            return Ok(None);
        }
        for i in start..=src.len() - pat.len() {
            m.step(1)?;
            if src[i] == pat[0] {
                m.bytes(pat.len())?;
                if &src[i..i + pat.len()] == pat {
                    return Ok(Some(Found { start: i, end: i + pat.len(), caps: Vec::new() }));
                }
            }
        }
        return Ok(None);
    }
    let anchor = pat.first() == Some(&b'^');
    let mut s = start;
    loop {
        if let Some(e) = m.run(s, anchor as usize)? {
            return Ok(Some(Found { start: s, end: e, caps: m.captures(s, e, !find)? }));
        }
        if s >= src.len() || anchor {
            return Ok(None);
        }
        s += 1;
    }
}

/// One step of a `gmatch` iterator: the next match from `*from` (a match may not end where
/// the previous one did); moves `*from` and `*last` past it.
pub fn gmatch_next(m: &mut Matcher, from: &mut usize, last: &mut Option<usize>) -> Result<Option<Vec<Cap>>, PatError> {
    let mut s = *from;
    while s <= m.src.len() {
        if let Some(e) = m.run(s, 0)? {
            if Some(e) != *last {
                *from = e;
                *last = Some(e);
                return Ok(Some(m.captures(s, e, true)?));
            }
        }
        s += 1;
    }
    *from = s;
    Ok(None)
}

/// `string.gsub`'s loop: `repl(matcher, start, end, out)` appends the replacement of one match
/// (and says whether it changed anything); returns the result (None: unchanged) and the count.
pub fn gsub<E>(
    m: &mut Matcher,
    max: Option<i64>,
    mut repl: impl FnMut(&mut Matcher, usize, usize, &mut Vec<u8>) -> Result<bool, E>,
    out_cap: usize,
    conv: impl Fn(PatError) -> E,
) -> Result<(Option<Vec<u8>>, i64), E> {
    let src = m.src;
    let max = max.unwrap_or(src.len() as i64 + 1);
    let anchor = m.pat.first() == Some(&b'^');
    let p0 = anchor as usize;
    let (mut s, mut last, mut n, mut changed) = (0usize, None, 0i64, false);
    let mut out = Vec::new();
    while n < max {
        let e = m.run(s, p0).map_err(&conv)?;
        match e {
            Some(e) if Some(e) != last => {
                n += 1;
                changed |= repl(m, s, e, &mut out)?;
                s = e;
                last = Some(e);
            }
            _ if s < src.len() => {
                out.push(src[s]);
                s += 1;
            }
            _ => break,
        }
        if out.len() > out_cap {
            return Err(conv(PatError::Bad(format!("gsub result over the {} MiB cap", out_cap >> 20))));
        }
        if anchor {
            break;
        }
    }
    if !changed {
        return Ok((None, n));
    }
    m.bytes(src.len() - s).map_err(&conv)?;
    out.extend_from_slice(&src[s..]);
    if out.len() > out_cap {
        return Err(conv(PatError::Bad(format!("gsub result over the {} MiB cap", out_cap >> 20))));
    }
    Ok((Some(out), n))
}

/// Appends a string replacement (`%0`-`%9`, `%%`) for the match `s..e`; `pos` writes a
/// position capture as Lua's tostring does.
pub fn add_replacement(m: &mut Matcher, repl: &[u8], s: usize, e: usize, out: &mut Vec<u8>) -> Result<(), PatError> {
    m.bytes(repl.len())?;
    let mut i = 0;
    while i < repl.len() {
        let c = repl[i];
        i += 1;
        if c != b'%' {
            out.push(c);
            continue;
        }
        let d = repl.get(i).copied().unwrap_or(0);
        i += 1;
        if d == b'%' {
            out.push(b'%');
        } else if d == b'0' {
            m.bytes(e - s)?;
            out.extend_from_slice(&m.src[s..e]);
        } else if d.is_ascii_digit() {
            match m.capture((d - b'1') as usize, s, e)? {
                Cap::Pos(p) => out.extend_from_slice(p.to_string().as_bytes()),
                Cap::Str(a, b) => {
                    m.bytes(b - a)?;
                    out.extend_from_slice(&m.src[a..b]);
                }
            }
        } else {
            return bad("invalid use of '%' in replacement string");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn find_s(s: &str, p: &str) -> Option<(usize, usize)> {
        let mut m = Matcher::new(s.as_bytes(), p.as_bytes(), 1 << 30);
        find(&mut m, None, false, true).unwrap().map(|f| (f.start + 1, f.end))
    }

    #[test]
    fn basics() {
        assert_eq!(find_s("hello world", "o w"), Some((5, 7)));
        assert_eq!(find_s("hello", "l+"), Some((3, 4)));
        assert_eq!(find_s("hello", "^h.-o$"), Some((1, 5)));
        assert_eq!(find_s("THE (quick) fox", "%((%a+)%)"), Some((5, 11)));
        assert_eq!(find_s("x = [[a]]", "%b[]"), Some((5, 9)));
        assert_eq!(find_s("THE quick", "%f[%a]%a+"), Some((1, 3)));
        assert_eq!(find_s("abc", "[^%a]"), None);
    }

    #[test]
    fn catastrophic_backtracking_runs_out_of_steps() {
        let s = "a".repeat(60);
        let p = "a-a-a-a-a-a-a-a-b";
        let mut m = Matcher::new(s.as_bytes(), p.as_bytes(), 100_000);
        assert_eq!(find(&mut m, None, false, true), Err(PatError::Budget));
    }

    #[test]
    fn deep_patterns_are_too_complex() {
        let s = "a".repeat(300);
        let p = "a?".repeat(300);
        let mut m = Matcher::new(s.as_bytes(), p.as_bytes(), 1 << 30);
        assert_eq!(find(&mut m, None, false, true), Err(PatError::Bad("pattern too complex".into())));
    }
}
