// An index must be constant.
param v = [1; 2; 3];
var k: scalar;
lmi c: k > v[k];
minimize k;
//~ E0202 @4:14 an index must be constant, but `k` depends on a decision variable
