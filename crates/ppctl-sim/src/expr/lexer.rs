//! The lexer: text to tokens with their 1-based columns (counted in characters).

use super::{error, ExprError};

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Num(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Open,
    Close,
}

#[derive(Debug, Clone)]
pub(super) struct Token {
    pub(super) tok: Tok,
    /// 1-based column of the first character.
    pub(super) col: usize,
    /// The characters as written, for messages.
    pub(super) src: String,
}

/// The tokens of `text`, or an error at the first character that starts none.
pub(super) fn lex(text: &str) -> Result<Vec<Token>, ExprError> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let start = i;
        let digit_at = |k: usize| chars.get(k).is_some_and(char::is_ascii_digit);
        let tok = if c.is_whitespace() {
            i += 1;
            continue;
        } else if c.is_ascii_digit() || (c == '.' && digit_at(i + 1)) {
            while digit_at(i) {
                i += 1;
            }
            if chars.get(i) == Some(&'.') {
                i += 1;
                while digit_at(i) {
                    i += 1;
                }
            }
            // An exponent only when digits follow, so that `2e` stays `2` then the name `e`.
            if matches!(chars.get(i), Some('e' | 'E')) {
                if digit_at(i + 1) {
                    i += 1;
                } else if matches!(chars.get(i + 1), Some('+' | '-')) && digit_at(i + 2) {
                    i += 2;
                }
                while digit_at(i) {
                    i += 1;
                }
            }
            let src: String = chars[start..i].iter().collect();
            match src.parse::<f64>() {
                Ok(x) if x.is_finite() => Tok::Num(x),
                _ => {
                    return Err(error(
                        text,
                        Some(start + 1),
                        format!("number `{src}` at column {} is too large", start + 1),
                    ))
                }
            }
        } else if c.is_ascii_alphabetic() || c == '_' {
            while chars
                .get(i)
                .is_some_and(|c| c.is_ascii_alphanumeric() || *c == '_')
            {
                i += 1;
            }
            Tok::Name(chars[start..i].iter().collect())
        } else {
            i += 1;
            match c {
                '+' => Tok::Plus,
                '-' => Tok::Minus,
                '*' => Tok::Star,
                '/' => Tok::Slash,
                '^' => Tok::Caret,
                '(' => Tok::Open,
                ')' => Tok::Close,
                _ => {
                    let hint = match c {
                        ',' => " (functions take one argument)",
                        'π' => " (write `pi`)",
                        _ => "",
                    };
                    return Err(error(
                        text,
                        Some(start + 1),
                        format!("unexpected character `{c}` at column {}{hint}", start + 1),
                    ));
                }
            }
        };
        tokens.push(Token {
            tok,
            col: start + 1,
            src: chars[start..i].iter().collect(),
        });
    }
    Ok(tokens)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_carry_their_columns_and_text() {
        let tokens = lex(" 2e + 1e-3*x_1").unwrap();
        let toks: Vec<Tok> = tokens.iter().map(|t| t.tok.clone()).collect();
        // `2e` is the number 2 then the name `e`: an exponent needs digits.
        assert_eq!(
            toks,
            [
                Tok::Num(2.0),
                Tok::Name("e".to_string()),
                Tok::Plus,
                Tok::Num(1e-3),
                Tok::Star,
                Tok::Name("x_1".to_string()),
            ]
        );
        let cols: Vec<usize> = tokens.iter().map(|t| t.col).collect();
        assert_eq!(cols, [2, 3, 5, 7, 11, 12]);
        assert_eq!(tokens[3].src, "1e-3");
        assert_eq!(lex("2e3").unwrap()[0].tok, Tok::Num(2000.0));
        assert!(lex(" \t\n").unwrap().is_empty());
    }

    #[test]
    fn unexpected_characters_are_named_with_a_hint() {
        let err = lex("sin(t, 2)").unwrap_err();
        assert_eq!(err.position, Some(6));
        assert!(
            err.message.ends_with("(functions take one argument)"),
            "{err}"
        );
        let err = lex("2*π").unwrap_err();
        assert_eq!(err.position, Some(3));
        assert!(
            err.message.contains("`π`") && err.message.contains("write `pi`"),
            "{err}"
        );
    }
}
