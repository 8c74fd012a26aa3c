// A block comment that is never closed.
var x: scalar;
/* this comment runs to the end of the file
minimize x;
//~ E0101 @3:1 unterminated block comment
