// A misspelt name gets a suggestion.
param gamma = 2;
var x: scalar;
lmi c: x > gamm;
minimize x;
//~ W0001 @2:7 param `gamma` is never used
//~ E0200 @4:12 unknown name `gamm`
