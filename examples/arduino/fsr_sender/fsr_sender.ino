// TouchAffect serial sender for an Arduino-class board (docs/recording.md#wiring).
// Reads N force-sensing resistors through analogue multiplexers and prints one line of values per
// frame at RATE_HZ: the N pressure readings (0..1023), then, with an accelerometer, x y z in g.
// The recorder reads it with
//   touchaffect record --input 'serial:///dev/ttyACM0?baud=115200&format=text&accel=3' ...
// and a protocol whose "sensors" say {"layout": "channels", "channels": N, "accelerometer": true}.

const int RATE_HZ = 50;
const int CHANNELS = 16;           // 16 FSRs on one CD74HC4067 multiplexer
const int MUX_SIGNAL = A0;         // the multiplexer's common pin
const int MUX_SELECT[4] = {2, 3, 4, 5};  // S0..S3
const bool HAS_ACCEL = false;      // set true and fill readAccel() for an accelerometer

void selectChannel(int c) {
  for (int b = 0; b < 4; ++b) digitalWrite(MUX_SELECT[b], (c >> b) & 1);
}

void readAccel(float* g) {  // replace with your accelerometer's driver (e.g. an ADXL345)
  g[0] = 0; g[1] = 0; g[2] = 1;
}

void setup() {
  Serial.begin(115200);
  for (int b = 0; b < 4; ++b) pinMode(MUX_SELECT[b], OUTPUT);
}

void loop() {
  static unsigned long next = micros();
  while ((long)(micros() - next) < 0) {}
  next += 1000000UL / RATE_HZ;
  for (int c = 0; c < CHANNELS; ++c) {
    selectChannel(c);
    delayMicroseconds(20);  // let the multiplexer settle
    if (c) Serial.print(' ');
    Serial.print(analogRead(MUX_SIGNAL));
  }
  if (HAS_ACCEL) {
    float g[3];
    readAccel(g);
    for (int i = 0; i < 3; ++i) { Serial.print(' '); Serial.print(g[i], 3); }
  }
  Serial.print('\n');
}
