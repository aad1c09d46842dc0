//! Every relative link and every `#anchor` in README.md and docs/*.md resolves:
//! 1. a file or folder target exists, read relative to the markdown file that names it (a target
//!    starting with `/` from the repository root), and does not climb out of the repository;
//! 2. an anchor (`file.md#slug`, or `#slug` within the same file) is the slug of one of the target
//!    file's headings under GitHub's rules: the heading's text with its inline markdown stripped
//!    (code spans keep their content, links their text), lowercased, every character that is not a
//!    letter, digit, mark, `_`, `-` or space removed, each space turned into `-`, and a repeated
//!    slug numbered `-1`, `-2`, … in the order the headings come;
//! 3. both chapter indexes, README.md's and docs/README.md's, name every chapter in docs/.
//!
//! Inline links (`[text](target)`, images too), reference definitions (`[label]: target`) and the
//! `href`/`src` of inline HTML are read; external links (`http:`, `https:`, `mailto:`) are skipped,
//! and so is everything inside fenced code blocks, inline code spans and HTML comments, headings
//! included. A setext heading (a line of `===` or `---` under a paragraph) is reported, because
//! its anchor would not be checked: the docs write ATX (`#`) headings.

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::path::{Path, PathBuf};

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and docs/*.md, as paths relative to the repository root.
fn markdown_files(root: &Path) -> Vec<String> {
    let mut files = vec!["README.md".to_string()];
    files.extend(chapters(root).iter().map(|name| format!("docs/{name}")));
    files
}

/// The file names of docs/*.md, sorted.
fn chapters(root: &Path) -> Vec<String> {
    let entries = fs::read_dir(root.join("docs")).expect("docs/ is readable");
    let mut names: Vec<String> = entries
        .map(|entry| entry.expect("a docs/ entry").file_name())
        .filter_map(|name| name.to_str().map(str::to_string))
        .filter(|name| {
            Path::new(name)
                .extension()
                .is_some_and(|ext| ext.eq_ignore_ascii_case("md"))
        })
        .collect();
    names.sort();
    names
}

/// Where the checker reads files: the checkout, or an in-memory sample.
trait Tree {
    /// Whether a file or folder exists at `rel` (`""` is the root).
    fn exists(&self, rel: &str) -> bool;
    /// The text of the file at `rel`, if it is a readable file.
    fn read(&self, rel: &str) -> Option<String>;
}

struct Disk(PathBuf);

impl Tree for Disk {
    fn exists(&self, rel: &str) -> bool {
        self.0.join(rel).exists()
    }

    fn read(&self, rel: &str) -> Option<String> {
        fs::read_to_string(self.0.join(rel)).ok()
    }
}

/// Files by relative path; a folder exists when some file lies under it.
struct Memory(BTreeMap<String, String>);

impl Tree for Memory {
    fn exists(&self, rel: &str) -> bool {
        let folder = format!("{rel}/");
        rel.is_empty()
            || self
                .0
                .keys()
                .any(|key| key == rel || key.starts_with(&folder))
    }

    fn read(&self, rel: &str) -> Option<String> {
        self.0.get(rel).cloned()
    }
}

/// What a check found: how many links it looked at, and every failure as
/// `file:line: link → why`.
struct Report {
    links: usize,
    failures: Vec<String>,
}

/// Checks every link of `files` (paths relative to the root of `tree`).
fn check(tree: &dyn Tree, files: &[String]) -> Report {
    let mut report = Report {
        links: 0,
        failures: Vec::new(),
    };
    let mut slug_cache: HashMap<String, Vec<String>> = HashMap::new();
    for file in files {
        let Some(text) = tree.read(file) else {
            report.failures.push(format!("{file}: cannot be read"));
            continue;
        };
        let prose = prose(&text);
        for line in setext_underlines(&prose) {
            report.failures.push(format!(
                "{file}:{line}: setext heading underline → write an ATX (`#`) heading so that its \
                 anchor is checked"
            ));
        }
        for link in links(&prose) {
            report.links += 1;
            if let Some(why) = resolve(tree, file, &link.target, &mut slug_cache) {
                report
                    .failures
                    .push(format!("{file}:{}: {} → {why}", link.line, link.target));
            }
        }
    }
    report
}

/// Why `target`, named in `file`, does not resolve; `None` when it does.
fn resolve(
    tree: &dyn Tree,
    file: &str,
    target: &str,
    slug_cache: &mut HashMap<String, Vec<String>>,
) -> Option<String> {
    let lower = target.to_ascii_lowercase();
    if ["http:", "https:", "mailto:"]
        .iter()
        .any(|scheme| lower.starts_with(scheme))
    {
        return None;
    }
    if target.is_empty() {
        return Some("empty link target".to_string());
    }
    let (path, anchor) = match target.split_once('#') {
        Some((path, anchor)) => (percent_decode(path), Some(percent_decode(anchor))),
        None => (percent_decode(target), None),
    };
    let rel = if path.is_empty() {
        file.to_string()
    } else {
        let base = if path.starts_with('/') {
            ""
        } else {
            file.rsplit_once('/').map_or("", |(dir, _)| dir)
        };
        let Some(rel) = normalize(base, &path) else {
            return Some("points outside the repository".to_string());
        };
        if !tree.exists(&rel) {
            return Some(format!("no file or folder `{rel}`"));
        }
        rel
    };
    let anchor = anchor.filter(|anchor| !anchor.is_empty())?;
    if !rel.to_ascii_lowercase().ends_with(".md") {
        if is_line_anchor(&anchor) {
            return None;
        }
        return Some(format!(
            "anchor #{anchor} into `{rel}`, which is not markdown"
        ));
    }
    if !slug_cache.contains_key(&rel) {
        let Some(text) = tree.read(&rel) else {
            return Some(format!("`{rel}` cannot be read"));
        };
        slug_cache.insert(rel.clone(), heading_slugs(&text));
    }
    let slugs = &slug_cache[&rel];
    if slugs.contains(&anchor) {
        return None;
    }
    let hint = slugs
        .iter()
        .find(|slug| slug.contains(anchor.as_str()))
        .map_or(String::new(), |slug| format!(" (did you mean #{slug}?)"));
    Some(format!(
        "no heading with the slug `{anchor}` in `{rel}`{hint}"
    ))
}

/// GitHub's line anchors into a source file: `L12` or `L12-L20`.
fn is_line_anchor(anchor: &str) -> bool {
    let line = |part: &str| {
        part.strip_prefix('L')
            .is_some_and(|digits| !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
    };
    match anchor.split_once('-') {
        Some((from, to)) => line(from) && line(to),
        None => line(anchor),
    }
}

/// `base/path` with `.` and `..` resolved, `/`-separated; a leading `/` in `path` starts from
/// the root. `None` when it climbs above the root.
fn normalize(base: &str, path: &str) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    let start = if path.starts_with('/') { "" } else { base };
    for part in start.split('/').chain(path.split('/')) {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            part => parts.push(part),
        }
    }
    Some(parts.join("/"))
}

/// `%XX` escapes decoded (as UTF-8); anything malformed is kept as written.
fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|pair| std::str::from_utf8(pair).ok())
            .and_then(|pair| u8::from_str_radix(pair, 16).ok());
        match (bytes[i], hex) {
            (b'%', Some(byte)) => {
                out.push(byte);
                i += 3;
            }
            (byte, _) => {
                out.push(byte);
                i += 1;
            }
        }
    }
    String::from_utf8(out).unwrap_or_else(|_| text.to_string())
}

/// One line of a markdown file outside fenced code blocks; `fenced` lines (the fences and what
/// lies between them) read as blank.
struct Line<'a> {
    text: &'a str,
    fenced: bool,
}

/// The lines of `text`, each marked as inside a fenced code block or not. A fence is a line
/// whose first non-blank characters are three or more backticks or tildes (indented fences
/// inside list items count too); it closes on a run of the same character at least as long,
/// with nothing after it.
fn prose(text: &str) -> Vec<Line<'_>> {
    let mut open: Option<(char, usize)> = None;
    let mut lines = Vec::new();
    for text in text.lines() {
        let trimmed = text.trim_start();
        let fence = ['`', '~'].into_iter().find_map(|mark| {
            let run = trimmed.chars().take_while(|&c| c == mark).count();
            (run >= 3).then_some((mark, run))
        });
        match (open, fence) {
            (None, Some(fence)) => {
                open = Some(fence);
                lines.push(Line { text, fenced: true });
            }
            (Some((mark, len)), Some((closing, run)))
                if closing == mark && run >= len && trimmed[run..].trim().is_empty() =>
            {
                open = None;
                lines.push(Line { text, fenced: true });
            }
            (Some(_), _) => lines.push(Line { text, fenced: true }),
            (None, None) => lines.push(Line {
                text,
                fenced: false,
            }),
        }
    }
    lines
}

/// The text outside fenced code blocks, the fenced lines blanked (so offsets still count lines),
/// with HTML comments and inline code spans blanked too.
fn visible_text(prose: &[Line<'_>]) -> Vec<char> {
    let mut chars: Vec<char> = Vec::new();
    for line in prose {
        if !line.fenced {
            chars.extend(line.text.chars());
        }
        chars.push('\n');
    }
    blank_html_comments(&mut chars);
    blank_code_spans(&mut chars);
    chars
}

/// Replaces every character of `chars[from..to]` but newlines with a space.
fn blank(chars: &mut [char], from: usize, to: usize) {
    for c in &mut chars[from..to] {
        if *c != '\n' {
            *c = ' ';
        }
    }
}

fn find(chars: &[char], from: usize, pattern: &str) -> Option<usize> {
    let pattern: Vec<char> = pattern.chars().collect();
    (from..chars.len()).find(|&i| chars[i..].starts_with(&pattern))
}

fn blank_html_comments(chars: &mut [char]) {
    let mut from = 0;
    while let Some(start) = find(chars, from, "<!--") {
        let end = find(chars, start + 4, "-->").map_or(chars.len(), |end| end + 3);
        blank(chars, start, end);
        from = end;
    }
}

/// Whether a blank line (the end of a paragraph) lies in `chars[from..to]`.
fn crosses_blank_line(chars: &[char], from: usize, to: usize) -> bool {
    let mut newline = false;
    for &c in &chars[from..to] {
        match c {
            '\n' if newline => return true,
            '\n' => newline = true,
            ' ' | '\t' => {}
            _ => newline = false,
        }
    }
    false
}

/// Inline code spans: a run of n backticks up to the next run of exactly n within the same
/// paragraph. A backslash escapes a backtick outside a span; a run with no partner is literal.
fn blank_code_spans(chars: &mut [char]) {
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == '\\' {
            i += 2;
            continue;
        }
        if chars[i] != '`' {
            i += 1;
            continue;
        }
        let run = backtick_run(chars, i);
        let close = closing_run(chars, i + run, run);
        match close {
            Some(close) if !crosses_blank_line(chars, i, close) => {
                blank(chars, i, close + run);
                i = close + run;
            }
            _ => i += run,
        }
    }
}

fn backtick_run(chars: &[char], at: usize) -> usize {
    chars[at..].iter().take_while(|&&c| c == '`').count()
}

/// Where the next run of exactly `run` backticks from `from` starts.
fn closing_run(chars: &[char], from: usize, run: usize) -> Option<usize> {
    let mut j = from;
    while j < chars.len() {
        if chars[j] == '`' {
            let len = backtick_run(chars, j);
            if len == run {
                return Some(j);
            }
            j += len;
        } else {
            j += 1;
        }
    }
    None
}

/// A link target and the (1-based) line it is on.
struct Link {
    line: usize,
    target: String,
}

/// Every link target in the visible text: inline links and images `](target)`, reference
/// definitions `[label]: target` and HTML `href="…"` / `src="…"`.
fn links(prose: &[Line<'_>]) -> Vec<Link> {
    let chars = visible_text(prose);
    let line_of = |at: usize| 1 + chars[..at].iter().filter(|&&c| c == '\n').count();
    let attributes: Vec<Vec<char>> = [" href=\"", " src=\""]
        .iter()
        .map(|attribute| attribute.chars().collect())
        .collect();
    let mut found = Vec::new();
    for i in 0..chars.len() {
        let escaped = i > 0 && chars[i - 1] == '\\';
        if chars[i] == ']' && chars.get(i + 1) == Some(&'(') && !escaped {
            let target = inline_destination(&chars[i + 2..]);
            found.push((i, target));
        }
        if chars[i] == ']'
            && chars.get(i + 1) == Some(&':')
            && !escaped
            && starts_definition(&chars, i)
        {
            let rest: String = chars[i + 2..].iter().take_while(|&&c| c != '\n').collect();
            let target = rest.split_whitespace().next().unwrap_or("");
            found.push((i, target.trim_matches(['<', '>']).to_string()));
        }
        for attribute in &attributes {
            if chars[i..].starts_with(attribute) {
                let start = i + attribute.len();
                let target: String = chars[start..].iter().take_while(|&&c| c != '"').collect();
                found.push((i, target));
            }
        }
    }
    found
        .into_iter()
        .map(|(at, target)| Link {
            line: line_of(at),
            target,
        })
        .collect()
}

/// Whether the `]` at `close` ends a `[label]` that opens its line (after up to 3 spaces).
fn starts_definition(chars: &[char], close: usize) -> bool {
    let line_start = chars[..close]
        .iter()
        .rposition(|&c| c == '\n')
        .map_or(0, |newline| newline + 1);
    let indent = chars[line_start..close]
        .iter()
        .take_while(|&&c| c == ' ')
        .count();
    indent <= 3 && chars.get(line_start + indent) == Some(&'[')
}

/// The destination of an inline link, read from just after its `(`: `<…>`, or up to the first
/// space or the `)` that balances the parentheses.
fn inline_destination(rest: &[char]) -> String {
    let rest: Vec<char> = rest
        .iter()
        .copied()
        .skip_while(|c| c.is_whitespace())
        .collect();
    if rest.first() == Some(&'<') {
        return rest[1..]
            .iter()
            .take_while(|&&c| c != '>' && c != '\n')
            .collect();
    }
    let mut depth = 0usize;
    let mut target = String::new();
    let mut chars = rest.iter();
    while let Some(&c) = chars.next() {
        match c {
            '\\' => {
                if let Some(&next) = chars.next() {
                    target.push(next);
                }
            }
            '(' => {
                depth += 1;
                target.push(c);
            }
            ')' if depth == 0 => break,
            ')' => {
                depth -= 1;
                target.push(c);
            }
            c if c.is_whitespace() => break,
            c => target.push(c),
        }
    }
    target
}

/// The lines (1-based) of setext heading underlines: `===` or `---` right under a paragraph line.
fn setext_underlines(prose: &[Line<'_>]) -> Vec<usize> {
    let is_underline = |text: &str| {
        let indent = text.len() - text.trim_start_matches(' ').len();
        let body = text.trim();
        indent <= 3
            && !body.is_empty()
            && (body.chars().all(|c| c == '=') || body.chars().all(|c| c == '-'))
    };
    let is_paragraph = |line: &Line<'_>| {
        let body = line.text.trim();
        !line.fenced
            && !body.is_empty()
            && !body.starts_with(['#', '|', '>', '-', '*', '+', '<'])
            && !is_underline(line.text)
    };
    prose
        .windows(2)
        .enumerate()
        .filter(|(_, pair)| !pair[1].fenced && is_underline(pair[1].text) && is_paragraph(&pair[0]))
        .map(|(i, _)| i + 2)
        .collect()
}

/// The slugs of a markdown file's ATX headings, in order, repeated ones numbered.
fn heading_slugs(text: &str) -> Vec<String> {
    let mut slugger = Slugger::default();
    prose(text)
        .iter()
        .filter(|line| !line.fenced)
        .filter_map(|line| atx_heading(line.text))
        .map(|heading| slugger.slug(&plain_text(heading)))
        .collect()
}

/// The raw text of an ATX heading (`# Title ##` → `Title`), if `line` is one.
fn atx_heading(line: &str) -> Option<&str> {
    let indent = line.len() - line.trim_start_matches(' ').len();
    let body = &line[indent..];
    let level = body.chars().take_while(|&c| c == '#').count();
    if indent > 3 || !(1..=6).contains(&level) {
        return None;
    }
    let rest = &body[level..];
    if !rest.is_empty() && !rest.starts_with([' ', '\t']) {
        return None;
    }
    let rest = rest.trim();
    // A closing run of `#`s goes when a space stands before it (or it is all there is).
    let without_hashes = rest.trim_end_matches('#');
    if without_hashes.is_empty() {
        return Some("");
    }
    if without_hashes.ends_with([' ', '\t']) {
        return Some(without_hashes.trim_end());
    }
    Some(rest)
}

/// GitHub's heading slugs (github-slugger): a slug already given is numbered `-1`, `-2`, …,
/// skipping any that is itself taken.
#[derive(Default)]
struct Slugger {
    occurrences: HashMap<String, usize>,
}

impl Slugger {
    fn slug(&mut self, heading: &str) -> String {
        let original = slug_base(heading);
        let mut slug = original.clone();
        while self.occurrences.contains_key(&slug) {
            let count = self.occurrences.entry(original.clone()).or_insert(0);
            *count += 1;
            slug = format!("{original}-{count}");
        }
        self.occurrences.insert(slug.clone(), 0);
        slug
    }
}

/// One heading's slug before numbering: lowercase, keep letters, digits, marks, `_`, `-` and
/// spaces, each space → `-`.
fn slug_base(text: &str) -> String {
    text.to_lowercase()
        .chars()
        .filter(|&c| c.is_alphanumeric() || matches!(c, '_' | '-' | ' ') || is_mark(c))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// Combining marks, which github-slugger keeps (`\p{M}`): the common combining blocks.
fn is_mark(c: char) -> bool {
    matches!(c, '\u{0300}'..='\u{036F}' | '\u{1AB0}'..='\u{1AFF}' | '\u{1DC0}'..='\u{1DFF}'
        | '\u{20D0}'..='\u{20FF}' | '\u{FE20}'..='\u{FE2F}')
}

/// A heading's text as GitHub renders it: code spans keep their content, links and images their
/// text, HTML tags, backslashes before punctuation and emphasis marks go.
fn plain_text(heading: &str) -> String {
    // Each character, and whether it came from a code span (and so is literal).
    let mut tokens: Vec<(char, bool)> = Vec::new();
    let chars: Vec<char> = heading.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '\\' if chars.get(i + 1).is_some_and(char::is_ascii_punctuation) => {
                tokens.push((chars[i + 1], true));
                i += 2;
            }
            '`' => {
                let run = backtick_run(&chars, i);
                if let Some(close) = closing_run(&chars, i + run, run) {
                    let content = code_span_content(&chars[i + run..close]);
                    tokens.extend(content.chars().map(|c| (c, true)));
                    i = close + run;
                } else {
                    tokens.extend(chars[i..i + run].iter().map(|&c| (c, true)));
                    i += run;
                }
            }
            c => {
                tokens.push((c, false));
                i += 1;
            }
        }
    }
    inline_text(&tokens)
}

/// A code span's content: one space is stripped from each end when both ends have one and the
/// content is not all spaces.
fn code_span_content(chars: &[char]) -> String {
    let content: String = chars.iter().collect();
    match content.strip_prefix(' ').and_then(|c| c.strip_suffix(' ')) {
        Some(inner) if !content.trim().is_empty() => inner.to_string(),
        _ => content,
    }
}

/// `tokens` with links reduced to their text, HTML tags dropped and emphasis marks removed.
fn inline_text(tokens: &[(char, bool)]) -> String {
    let is = |at: usize, want: char| tokens.get(at) == Some(&(want, false));
    let mut out = String::new();
    let mut i = 0;
    while i < tokens.len() {
        let (c, literal) = tokens[i];
        if literal {
            out.push(c);
            i += 1;
            continue;
        }
        if c == '['
            && let Some((text_end, link_end)) = link_at(tokens, i)
        {
            // An image's `!` goes with it.
            if out.ends_with('!') {
                out.pop();
            }
            out.push_str(&inline_text(&tokens[i + 1..text_end]));
            i = link_end + 1;
            continue;
        }
        if c == '<'
            && let Some(close) = (i + 1..tokens.len()).find(|&j| is(j, '>'))
        {
            let tag: String = tokens[i + 1..close].iter().map(|&(c, _)| c).collect();
            if tag
                .trim_start_matches('/')
                .starts_with(|c: char| c.is_ascii_alphabetic())
            {
                i = close + 1;
                continue;
            }
        }
        if c == '*' {
            i += 1;
            continue;
        }
        if c == '_' {
            // Emphasis, not a word's own underscore (`PSS_Social`): a run of `_` at a word edge.
            let run = tokens[i..]
                .iter()
                .take_while(|&&t| t == ('_', false))
                .count();
            let before = i.checked_sub(1).map(|j| tokens[j].0);
            let after = tokens.get(i + run).map(|&(c, _)| c);
            let inside_word = before.is_some_and(char::is_alphanumeric)
                && after.is_some_and(char::is_alphanumeric);
            if !inside_word {
                i += run;
                continue;
            }
            out.extend(std::iter::repeat_n('_', run));
            i += run;
            continue;
        }
        out.push(c);
        i += 1;
    }
    out
}

/// For a `[` at `open`: where its `]` is and where the `)` closing `(destination)` is, when the
/// bracket opens an inline link.
fn link_at(tokens: &[(char, bool)], open: usize) -> Option<(usize, usize)> {
    let closing = |from: usize, open_char: char, close_char: char| {
        let mut depth = 0usize;
        for (j, &token) in tokens.iter().enumerate().skip(from) {
            if token == (open_char, false) {
                depth += 1;
            } else if token == (close_char, false) {
                if depth == 0 {
                    return Some(j);
                }
                depth -= 1;
            }
        }
        None
    };
    let text_end = closing(open + 1, '[', ']')?;
    if tokens.get(text_end + 1) != Some(&('(', false)) {
        return None;
    }
    let link_end = closing(text_end + 2, '(', ')')?;
    Some((text_end, link_end))
}

#[test]
fn every_relative_link_and_anchor_resolves() {
    let root = repo_root();
    let files = markdown_files(&root);
    let report = check(&Disk(root), &files);
    // README.md and the manual hold a few hundred links: finding none means the reader broke.
    assert!(
        report.links > 100,
        "only {} links found in {} files",
        report.links,
        files.len()
    );
    assert!(
        report.failures.is_empty(),
        "{} broken link(s) among the {} in README.md and docs/*.md:\n{}",
        report.failures.len(),
        report.links,
        report.failures.join("\n")
    );
}

/// The targets of the links that open an index entry: a table row's first cell
/// (`| [name](target) | …`) or a list item (`- [name](target) …`), the anchor left off.
fn index_entries(text: &str) -> Vec<String> {
    let lines = prose(text);
    let mut entries = Vec::new();
    let mut previous_line = 0;
    for link in links(&lines) {
        // Only the first link of a line can open its entry.
        if link.line == previous_line {
            continue;
        }
        previous_line = link.line;
        let line = lines[link.line - 1].text.trim_start();
        let entry = line
            .strip_prefix('|')
            .or_else(|| line.strip_prefix(['-', '*']))
            .map(str::trim_start);
        if entry.is_some_and(|entry| entry.starts_with('[')) {
            let path = link.target.split('#').next().unwrap_or_default();
            entries.push(path.to_string());
        }
    }
    entries
}

#[test]
fn both_chapter_indexes_name_every_chapter() {
    let root = repo_root();
    let mut missing = Vec::new();
    for (index, prefix) in [("README.md", "docs/"), ("docs/README.md", "")] {
        let text = fs::read_to_string(root.join(index)).expect("the index is readable");
        let entries = index_entries(&text);
        for chapter in chapters(&root).into_iter().filter(|c| c != "README.md") {
            let wanted = format!("{prefix}{chapter}");
            if !entries.contains(&wanted) {
                missing.push(format!("{index}: no index entry links to {wanted}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "chapters missing from an index:\n{}",
        missing.join("\n")
    );
}

#[test]
fn slugs_follow_githubs_rules() {
    let cases = [
        (
            "6. Does it matter for the robot?",
            "6-does-it-matter-for-the-robot",
        ),
        (
            "§6. Does it matter for the robot?",
            "6-does-it-matter-for-the-robot",
        ),
        (
            "7. PSS shaping and the experiment configurations",
            "7-pss-shaping-and-the-experiment-configurations",
        ),
        ("Evaluation: `throng eval`", "evaluation-throng-eval"),
        ("Lidar (`[observation] lidar`)", "lidar-observation-lidar"),
        (
            "Results ([`assets/results/reproduce/`](../assets/results/reproduce/))",
            "results-assetsresultsreproduce",
        ),
        (
            "PSS_Social: the shipped policies",
            "pss_social-the-shipped-policies",
        ),
        (
            "7.3 Global combination and the β3 schedule",
            "73-global-combination-and-the-β3-schedule",
        ),
        (
            "Reward ablation (the paper's T8)",
            "reward-ablation-the-papers-t8",
        ),
        ("Crowds beyond 24 — N ≤ 64", "crowds-beyond-24--n--64"),
        (
            "*Emphasis*, __strong__ and _under_",
            "emphasis-strong-and-under",
        ),
        (
            "`snake_case` in code, \\_escaped\\_",
            "snake_case-in-code-_escaped_",
        ),
        ("Heading <em>with</em> HTML", "heading-with-html"),
        ("Résumé ÜBER", "résumé-über"),
    ];
    for (heading, want) in cases {
        assert_eq!(slug_base(&plain_text(heading)), want, "heading {heading:?}");
    }
}

#[test]
fn repeated_headings_are_numbered_like_github() {
    let text =
        "# Results\n## Results\n```\n# Results\n```\n### Results\n# a-1\n# a\n# a\n# Closed ##\n";
    assert_eq!(
        heading_slugs(text),
        [
            "results",
            "results-1",
            "results-2",
            "a-1",
            "a",
            "a-2",
            "closed"
        ]
    );
}

#[test]
fn the_checker_finds_broken_links_in_a_sample() {
    let guide = "\
# Guide

## Setup

See [the other page](other.md#second-part), [its top](other.md), [setup](#setup),
[the folder](sub/) and [the front page](../README.md), which this sample lacks.
[A missing file](missing.md) and [a missing anchor](other.md#third-part) and
[a missing local anchor](#set-up), [external](https://example.com/x.md) and
`[in code](nowhere.md)`, ![a picture](sub/picture.png), [line](sub/code.rs#L3-L9).

```sh
[in a fence](nowhere.md)
# Fenced heading
```

[no fenced heading](#fenced-heading) <!-- [commented](nowhere.md) -->
[a split
link](sub/gone.txt) and [the same heading twice](other.md#part-1).

[ref]: sub/absent.md
";
    let other = "# Other\n\n## Second part\n\n## Part\n\n## Part\n";
    let tree = Memory(BTreeMap::from([
        ("docs/guide.md".to_string(), guide.to_string()),
        ("docs/other.md".to_string(), other.to_string()),
        ("docs/sub/picture.png".to_string(), String::new()),
        ("docs/sub/code.rs".to_string(), String::new()),
    ]));
    let report = check(&tree, &["docs/guide.md".to_string()]);
    assert_eq!(
        report.failures,
        [
            "docs/guide.md:6: ../README.md → no file or folder `README.md`",
            "docs/guide.md:7: missing.md → no file or folder `docs/missing.md`",
            "docs/guide.md:7: other.md#third-part → no heading with the slug `third-part` in \
             `docs/other.md`",
            "docs/guide.md:8: #set-up → no heading with the slug `set-up` in `docs/guide.md`",
            "docs/guide.md:16: #fenced-heading → no heading with the slug `fenced-heading` in \
             `docs/guide.md`",
            "docs/guide.md:18: sub/gone.txt → no file or folder `docs/sub/gone.txt`",
            "docs/guide.md:20: sub/absent.md → no file or folder `docs/sub/absent.md`",
        ]
    );
    // Every link but the three in code, the fence and the comment, the external one included.
    assert_eq!(report.links, 15);
}

#[test]
fn paths_climbing_out_of_the_repository_are_reported() {
    let tree = Memory(BTreeMap::from([(
        "README.md".to_string(),
        "[up](../elsewhere.md) and [a typo](#nowhere)\n\n# Title\n\nTitle\n---\n".to_string(),
    )]));
    let report = check(&tree, &["README.md".to_string()]);
    assert_eq!(
        report.failures,
        [
            "README.md:6: setext heading underline → write an ATX (`#`) heading so that its \
             anchor is checked",
            "README.md:1: ../elsewhere.md → points outside the repository",
            "README.md:1: #nowhere → no heading with the slug `nowhere` in `README.md`",
        ]
    );
}

/// The repository paths a markdown text names in code spans (`` `src/…` ``, `` `tests/…` ``,
/// `` `tools/…` ``, `` `examples/…` ``), with their line numbers: the source files the manual
/// points a reader to, which a rename must carry along.
fn code_paths(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in text.lines().enumerate() {
        for piece in line.split('`').skip(1).step_by(2) {
            let path = piece.split([' ', ':', '#']).next().unwrap_or("");
            let named = ["src/", "tests/", "tools/", "examples/"]
                .iter()
                .any(|p| path.starts_with(p));
            if named && !path.contains(['*', '{', '<', '…']) {
                found.push((
                    i + 1,
                    path.trim_end_matches([',', '.', ';', ')']).to_string(),
                ));
            }
        }
    }
    found
}

#[test]
fn every_source_path_the_docs_name_exists() {
    let root = repo_root();
    let mut missing = Vec::new();
    let mut checked = 0;
    for file in markdown_files(&root) {
        let text = std::fs::read_to_string(root.join(&file)).unwrap();
        for (line, path) in code_paths(&text) {
            checked += 1;
            if !root.join(&path).exists() {
                missing.push(format!("{file}:{line}: `{path}` does not exist"));
            }
        }
    }
    assert!(
        checked > 20,
        "only {checked} source paths found in the docs"
    );
    assert!(
        missing.is_empty(),
        "source paths in the docs that do not exist:\n{}",
        missing.join("\n")
    );
    // the scan itself: a path in a code span, a pattern and prose left out
    let sample = "see `src/sim/mod.rs` and `src/rl/*.rs`, not src/x.rs; `tests/a.rs:12`";
    assert_eq!(
        code_paths(sample),
        [
            (1, "src/sim/mod.rs".to_string()),
            (1, "tests/a.rs".to_string())
        ]
    );
}
