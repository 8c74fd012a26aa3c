// A misspelt function name.
var P: sym(2);
minimize trace(P);
//~ E0204 @3:10 unknown function `trace`
