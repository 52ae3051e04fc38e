//! MAGIC's line syntax read into an AST: one statement a line, optional
//! `L:` label in front, `!` comments. The grammar is `docs/classic-syntax.md`.
//! Every node keeps its 1-based line and column (in characters), so errors
//! and the translator's line map point at the `.mac` file. By job: the tree
//! (`ast`), names (`names`), the line cursor (`cursor`), values (`expr`),
//! lines and statements (`lines`).

mod ast;
mod cursor;
mod expr;
mod lines;
mod names;

pub use ast::{Arg, BinOp, Expr, Line, Pos, Stmt, SyntaxError, Target};
pub use expr::MAX_EXPR_DEPTH;
pub use lines::{forbidden_character, parse_lines};
pub use names::check_settable;

#[cfg(test)]
mod tests {
    use super::lines::parse_line;
    use super::*;

    fn stmt(text: &str) -> Stmt {
        parse_line(1, text).unwrap().stmt.unwrap()
    }

    /// An expression written back, without places.
    fn show(e: &Expr) -> String {
        match e {
            Expr::Num { value, .. } => format!("{value}"),
            Expr::Str { text, .. } => format!("'{text}'"),
            Expr::Var { name, .. } => name.clone(),
            Expr::Elem { array, index, .. } => format!("{array}({})", show(index)),
            Expr::Neg { expr, .. } => format!("(-{})", show(expr)),
            Expr::Paren { expr, .. } => format!("[{}]", show(expr)),
            Expr::Bin {
                op, left, right, ..
            } => format!("({} {} {})", show(left), op.symbol(), show(right)),
        }
    }

    fn call_args(text: &str) -> Vec<Option<String>> {
        match stmt(text) {
            Stmt::Call { args, .. } => args.iter().map(|a| a.expr.as_ref().map(show)).collect(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn blank_and_comma_forms_give_the_same_slots() {
        assert_eq!(
            call_args("readi2 2 'phi.mg2'"),
            call_args("readi2,2,'phi.mg2'")
        );
        let slots = call_args("examine, 2, , , , , num");
        assert_eq!(slots.len(), 6);
        assert!(slots[1..5].iter().all(Option::is_none));
        assert!(slots[5].as_deref().unwrap().contains("num"));
        assert_eq!(call_args("examine 2, , , , , num"), slots);
    }

    #[test]
    fn arithmetic_binds_products_first_and_keeps_places() {
        assert_eq!(
            call_args("addc 1 -360/limit 1")[1].as_deref(),
            Some("((-360) / limit)")
        );
        assert_eq!(
            call_args("multc workfr+1 -1*n*b(n) workfr+1"),
            [
                Some("(workfr + 1)".to_string()),
                Some("(((-1) * n) * b(n))".to_string()),
                Some("(workfr + 1)".to_string())
            ]
        );
        let Stmt::Assign { expr, .. } = stmt("x = a + b*c - d/(e-f)") else {
            panic!()
        };
        assert_eq!(show(&expr), "((a + (b * c)) - (d / [(e - f)]))");
        let Stmt::Call { args, .. } = stmt("addc 1 -360/limit 1") else {
            panic!()
        };
        let Some(Expr::Bin { left, pos, .. }) = &args[1].expr else {
            panic!("{args:?}")
        };
        assert_eq!((left.pos().col, pos.col), (8, 12));
        assert_eq!(call_args("sinfr 1 10 .5e1")[2].as_deref(), Some("5"));
    }

    #[test]
    fn labels_comments_and_keywords() {
        let l = parse_line(3, "al: add workfr+2 outfr outfr ! sum").unwrap();
        assert_eq!(l.label.as_ref().unwrap().0, "al");
        assert_eq!(l.comment.as_deref(), Some(" sum"));
        assert!(matches!(l.stmt, Some(Stmt::Call { ref name, .. }) if name == "add"));
        let l = parse_line(1, "! just a note").unwrap();
        assert!(l.stmt.is_none() && l.comment.is_some());
        assert!(matches!(stmt("IF x-1 a exit B"), Stmt::If { .. }));
        assert!(matches!(stmt("do 10 n 1 8"), Stmt::Do { step: None, .. }));
        assert!(matches!(stmt("num=num-1"), Stmt::Assign { .. }));
        assert!(matches!(stmt("ADDC 1 2 3"), Stmt::Call { ref name, .. } if name == "addc"));
        assert!(
            matches!(stmt("continue  margin text"), Stmt::Continue { ref text } if text == "margin text")
        );
    }

    #[test]
    fn bad_lines_are_located() {
        let e = parse_line(4, "addc 1 .. 2").unwrap_err();
        assert_eq!(e.pos, Pos { line: 4, col: 8 });
        let e = parse_line(1, "readi2,2,'phi.mg2").unwrap_err();
        assert!(e.message.contains("closing quote"), "{e:?}");
        let e = parse_line(1, "if x a b").unwrap_err();
        assert!(e.message.contains("L1 L2 L3"), "{e:?}");
        let e = parse_line(1, "x = 2**3").unwrap_err();
        assert_eq!(e.pos.col, 6);
    }
}
