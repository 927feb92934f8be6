//! Deterministic mutations of valid files, for the parsers' "an error, never a panic" tests:
//! a small stand-in for a fuzzer that runs on stable Rust in every `cargo test`.

/// `n` mutations of `seed`, the same every run: truncations, flipped and overwritten bytes,
/// inserted and deleted runs, and numbers replaced by extreme ones.
pub(crate) fn mutations(seed: &[u8], n: usize) -> impl Iterator<Item = Vec<u8>> + '_ {
    let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ seed.len() as u64;
    let mut next = move || {
        // xorshift64*
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        state.wrapping_mul(0x2545_F491_4F6C_DD1D)
    };
    const NUMBERS: [&[u8]; 8] =
        [b"0", b"-1", b"4294967295", b"99999999999999999999", b"nan", b"inf", b"1e39", b"3"];
    (0..n).map(move |_| {
        let mut out = seed.to_vec();
        for _ in 0..1 + next() % 3 {
            let len = out.len().max(1);
            let at = (next() as usize) % len;
            match next() % 6 {
                0 => out.truncate(at),
                1 => {
                    if let Some(b) = out.get_mut(at) {
                        *b ^= 1 << (next() % 8);
                    }
                }
                2 => {
                    if let Some(b) = out.get_mut(at) {
                        *b = next() as u8;
                    }
                }
                3 => {
                    let run: Vec<u8> = (0..1 + next() % 8).map(|_| next() as u8).collect();
                    out.splice(at.min(out.len())..at.min(out.len()), run);
                }
                4 => {
                    let end = (at + 1 + (next() as usize) % 16).min(out.len());
                    out.drain(at.min(end)..end);
                }
                _ => {
                    // The digits around `at`, replaced by an extreme number.
                    let is_digit = |b: &u8| b.is_ascii_digit();
                    if out.get(at).is_some_and(is_digit) {
                        let start = out[..at].iter().rposition(|b| !is_digit(b)).map_or(0, |i| i + 1);
                        let end = out[at..].iter().position(|b| !is_digit(b)).map_or(out.len(), |i| at + i);
                        let number = NUMBERS[(next() as usize) % NUMBERS.len()];
                        out.splice(start..end, number.iter().copied());
                    }
                }
            }
        }
        out
    })
}
