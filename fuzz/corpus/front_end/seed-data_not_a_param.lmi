// `--set` of a name that is not a param.
//@ set gama=3
param gamma = 2;
var x: scalar;
lmi c: x >= gamma;
minimize x;
//~ E0207 @--set gama:1:1 `gama` is not a param of this spec
