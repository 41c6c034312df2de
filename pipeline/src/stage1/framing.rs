//! Framing of a series into overlapping windows (paper eq 4).

/// Eq 4 as printed: `N_m = ⌊(N_y − L)/(M − L)⌋ + 1` for frames of length
/// `frame_len` (`M`) with overlap `overlap` (`L`) in `n_samples` (`N_y`).
///
/// Eq 4 counts one frame more than fits: its last frame would end at
/// `(N_m − 1)(M − L) + M = N_y + (M − L) − ((N_y − L) mod (M − L))`, past the
/// series whenever the remainder is below `M − L` (always, for the paper's
/// numbers). The paper's own counts elsewhere are the frames that fit,
/// [`complete_frames`]: `N_t = 1741` for 10500 samples and `N_I = 241` for
/// 1501. Stage I uses [`complete_frames`]; this function is kept for the
/// figures (`N_m = 2492` for `N_y = 15000`, `M = 60`, `L = 54`).
///
/// # Panics
/// Panics if `overlap >= frame_len`.
pub fn frame_count(n_samples: usize, frame_len: usize, overlap: usize) -> usize {
    assert!(
        overlap < frame_len,
        "Expected overlap < frame_len, got overlap = {overlap}, frame_len = {frame_len}"
    );
    if n_samples < overlap {
        return 0;
    }
    (n_samples - overlap) / (frame_len - overlap) + 1
}

/// Frames of `M` samples, advancing by `M − L`, that lie wholly inside
/// `n_samples`: `⌊(N_y − M)/(M − L)⌋ + 1`, 0 when `N_y < M`.
///
/// # Panics
/// Panics if `overlap >= frame_len`.
pub fn complete_frames(n_samples: usize, frame_len: usize, overlap: usize) -> usize {
    assert!(
        overlap < frame_len,
        "Expected overlap < frame_len, got overlap = {overlap}, frame_len = {frame_len}"
    );
    if n_samples < frame_len {
        return 0;
    }
    (n_samples - frame_len) / (frame_len - overlap) + 1
}

/// First sample of frame `index` (0-based): frames advance by the hop `M − L`.
pub fn frame_start(index: usize, frame_len: usize, overlap: usize) -> usize {
    index * (frame_len - overlap)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_frame_counts() {
        // Paper §4.A: N_y = 15000, M = 60, L = 54 gives N_m = 2492 by eq 4.
        assert_eq!(frame_count(15000, 60, 54), 2492);
        // The frames that fit: the paper's N_t = 1741 (10500) and N_I = 241 (1501).
        assert_eq!(complete_frames(15000, 60, 54), 2491);
        assert_eq!(complete_frames(10500, 60, 54), 1741);
        assert_eq!(complete_frames(1501, 60, 54), 241);
        assert_eq!(frame_count(10500, 60, 54), 1742);
        assert_eq!(complete_frames(59, 60, 54), 0);
        assert_eq!(complete_frames(60, 60, 54), 1);
        assert_eq!(complete_frames(65, 60, 54), 1);
        assert_eq!(complete_frames(66, 60, 54), 2);
        // The last complete frame ends inside the series, eq 4's last one past it.
        let n = complete_frames(15000, 60, 54);
        assert!(frame_start(n - 1, 60, 54) + 60 <= 15000);
        assert!(frame_start(n, 60, 54) + 60 > 15000);
        assert_eq!(frame_count(15000, 60, 54), n + 1);
    }
}
