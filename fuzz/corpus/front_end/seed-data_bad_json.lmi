// A data file that is not valid JSON.
//@ data {"a": [1, 2,}
param a: vector(2);
var x: scalar;
minimize x;
//~ E0210 @data.json:1:13 `data.json` is not valid JSON: expected value at line 1 column 13
