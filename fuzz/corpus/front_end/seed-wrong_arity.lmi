// A built-in called with the wrong number of arguments.
var P: sym(2);
lmi c: P > eye(2, 3, 4);
//~ E0205 @3:12 `eye` takes 1 argument, found 3
