// A file with only comments has nothing to solve: an error, not "solved, verified".
/* Not even in a block comment. */
//~ E0314 @1:1 expected at least one constraint or an objective, found none
