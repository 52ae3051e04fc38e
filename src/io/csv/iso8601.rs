//! ISO 8601 date-times, for a logger's time column.

/// An ISO 8601 date-time, `YYYY-MM-DDTHH:MM:SS[.fraction][Z|±HH:MM|±HHMM]`
/// (a space may stand for the `T`), as nanoseconds since
/// 1970-01-01T00:00:00Z; without a zone it is taken as UTC. Leap seconds
/// (`:60`) are refused.
pub fn parse_iso8601(text: &str) -> Result<i128, String> {
    let bad = |why: &str| Err(format!("is not an ISO 8601 date-time ({why})"));
    let b = text.as_bytes();
    let digits = |from: usize, n: usize| -> Option<i64> {
        let s = b.get(from..from + n)?;
        s.iter()
            .all(u8::is_ascii_digit)
            .then(|| s.iter().fold(0i64, |v, &d| v * 10 + i64::from(d - b'0')))
    };
    if b.len() < 19 {
        return bad("YYYY-MM-DDTHH:MM:SS expected");
    }
    let (Some(year), Some(month), Some(day)) = (digits(0, 4), digits(5, 2), digits(8, 2)) else {
        return bad("the date is not YYYY-MM-DD");
    };
    if b[4] != b'-' || b[7] != b'-' || !(b[10] == b'T' || b[10] == b't' || b[10] == b' ') {
        return bad("the date is not YYYY-MM-DD followed by T");
    }
    let (Some(hour), Some(minute), Some(second)) = (digits(11, 2), digits(14, 2), digits(17, 2))
    else {
        return bad("the time is not HH:MM:SS");
    };
    if b[13] != b':' || b[16] != b':' {
        return bad("the time is not HH:MM:SS");
    }
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let days_in = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if !(1..=12).contains(&month) || day < 1 || day > days_in[month as usize - 1] {
        return bad("no such day");
    }
    if hour > 23 || minute > 59 || second > 59 {
        return bad("no such time of day");
    }
    let mut i = 19;
    let mut nanos: i128 = 0;
    if i < b.len() && (b[i] == b'.' || b[i] == b',') {
        i += 1;
        let start = i;
        let mut scale: i128 = 100_000_000;
        while i < b.len() && b[i].is_ascii_digit() {
            nanos += i128::from(b[i] - b'0') * scale;
            scale /= 10;
            i += 1;
        }
        if i == start {
            return bad("no digits after the decimal sign");
        }
    }
    let offset_s: i64 = match &b[i..] {
        [] | [b'Z'] | [b'z'] => 0,
        [sign @ (b'+' | b'-'), rest @ ..] => {
            let (h, m) = match rest {
                [h1, h2, b':', m1, m2] | [h1, h2, m1, m2] => ([*h1, *h2], [*m1, *m2]),
                [h1, h2] => ([*h1, *h2], [b'0', b'0']),
                _ => return bad("the zone is not ±HH:MM"),
            };
            if !h.iter().chain(&m).all(u8::is_ascii_digit) {
                return bad("the zone is not ±HH:MM");
            }
            let v = i64::from(h[0] - b'0') * 36_000
                + i64::from(h[1] - b'0') * 3600
                + i64::from(m[0] - b'0') * 600
                + i64::from(m[1] - b'0') * 60;
            if *sign == b'+' {
                v
            } else {
                -v
            }
        }
        _ => return bad("unexpected text after the time"),
    };
    // Days from 1970-01-01 in the proleptic Gregorian calendar (H. Hinnant's
    // days_from_civil).
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let seconds = days * 86_400 + hour * 3600 + minute * 60 + second - offset_s;
    Ok(i128::from(seconds) * 1_000_000_000 + nanos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_8601_date_times() {
        assert_eq!(parse_iso8601("1970-01-01T00:00:00Z").unwrap(), 0);
        assert_eq!(
            parse_iso8601("1969-12-31T23:59:59.25").unwrap(),
            -750_000_000
        );
        // 2024-02-29T12:00:00+02:00 is 10:00 UTC: 1709200800 s.
        assert_eq!(
            parse_iso8601("2024-02-29T12:00:00+02:00").unwrap(),
            1_709_200_800 * 1_000_000_000
        );
        assert_eq!(
            parse_iso8601("2024-02-29T12:00:00.000000001Z").unwrap() % 10,
            1
        );
        for bad in [
            "2024-13-01T00:00:00",
            "2024-01-01",
            "2024-01-01T24:00:00",
            "2024-01-01T00:00:00 UTC",
        ] {
            assert!(parse_iso8601(bad).is_err(), "{bad}");
        }
    }
}
