MODULE RoSi3D_T_ROB2_P1
  CONST robtarget p1 := [[-100,-50,235],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p2 := [[-100,-50,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p3 := [[100,-50,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p4 := [[100,-50,235],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p5 := [[100,50,235],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p6 := [[100,50,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p7 := [[25.882,146.593,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p8 := [[-86.603,100,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p9 := [[-96.593,75.882,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p10 := [[-100,50,135],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p11 := [[-100,50,235],[0,0.998972774,-0.045314421,0],[-1,-1,1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];

  PROC Path1()
    MoveJ p1, vJoint, z10, tHotAirGun \WObj:=wWorkpiece;
    MoveL p2, vTransit, z10, tHotAirGun \WObj:=wWorkpiece;
    TriggL p3, vProcess, trOn \T2:=trOff, z1, tHotAirGun \WObj:=wWorkpiece;
    MoveL p4, vTransit, z10, tHotAirGun \WObj:=wWorkpiece;
    MoveL p5, vTransit, z10, tHotAirGun \WObj:=wWorkpiece;
    MoveL p6, vTransit, z10, tHotAirGun \WObj:=wWorkpiece;
    TriggC p7, p8, vProcess, trOn, z1, tHotAirGun \WObj:=wWorkpiece;
    TriggC p9, p10, vProcess, trOff, z1, tHotAirGun \WObj:=wWorkpiece;
    MoveL p11, vTransit, z10, tHotAirGun \WObj:=wWorkpiece;
  ENDPROC
ENDMODULE
