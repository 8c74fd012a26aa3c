// Division by a zero constant.
param z = 0;
var t: scalar;
lmi c: t/z > 1;
minimize t;
//~ E0404 @4:10 division by zero
