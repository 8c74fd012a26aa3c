// An unknown name with nothing close to it.
var x: scalar;
lmi c: x > zeta_undefined;
minimize x;
//~ E0200 @3:12 unknown name `zeta_undefined`
