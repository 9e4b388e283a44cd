MODULE RoSi3D_T_ROB2
  ! RoSi3D dry program of T_ROB2 (IRB2400_16), generated.
  ! Robot base in the world frame: [[0,1050,0],[1,0,0,0]]
  ! Planned duration 7.7 s after waiting 8.2 s.
  TASK PERS tooldata tHotAirGun := [TRUE,[[160,0,120],[0.707106781,0,0.707106781,0]],[1,[40,0,110],[1,0,0,0],0,0,0]];
  PERS wobjdata wWorkpiece := [FALSE,TRUE,"",[[0,0,800],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
  CONST speeddata vProcess := [100,500,5000,1000];
  CONST speeddata vTransit := [500,500,5000,1000];
  CONST speeddata vJoint := [1000,500,5000,1000];
  CONST jointtarget jHome := [[0,0,0,0,30,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  PERS tasks tlRoSi{2} := [["T_ROB1"],["T_ROB2"]];
  VAR syncident syStart;
  VAR syncident sySprayDone;
  VAR syncident syDryDone;
  VAR triggdata trOn;
  VAR triggdata trOff;

  PROC main()
    ConfJ \On;
    ConfL \Off;
    TriggIO trOn, 0 \Start \DOp:=doHeat, 1;
    TriggIO trOff, 0 \DOp:=doHeat, 0;
    MoveAbsJ jHome, vJoint, fine, tHotAirGun;
    WaitSyncTask syStart, tlRoSi;
    WaitSyncTask \InPos, sySprayDone, tlRoSi;
    Path1;
    MoveAbsJ jHome, vJoint, fine, tHotAirGun;
    WaitSyncTask \InPos, syDryDone, tlRoSi;
  ENDPROC
ENDMODULE
